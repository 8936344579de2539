#!/usr/bin/env python3
"""Refuses a layout name written as a string literal outside core/io/layout_paths.h.

Every file and folder name of the on-disk layout lives in core/io/layout_paths.h; a second
spelling elsewhere is how two names for one file came about before (kPvRaw and kRawPosesFile).
Reads the names from that header and looks for them, quoted, in core/, app/ and views/. Comments
are passed over; a name that is also a JSON key, a command's or a benchmark's name (the COCO
format's "segmentation", `hocap labels import`) is allowed where it stands as one.

  check_layout_paths.py SOURCE_DIR          exit 1 and a line per literal found
  check_layout_paths.py SOURCE_DIR --self   shows that a planted literal is found
"""
import pathlib
import re
import sys
import tempfile

root = pathlib.Path(sys.argv[1])
header = root / "core/io/layout_paths.h"
names = dict(re.findall(r'inline constexpr const char\* (k\w+) = "([^"]+)";', header.read_text()))
values = {v: k for k, v in names.items()}
# Plain words that are also other things' names (a stage, a command, an export format's own
# folder): not checked; the paths that hold them are.
generic = {"labels", "import", "jobs", "calibration", "segmentation"}

def uses_as_name(line, start, end):
    before, after = line[:start].rstrip(), line[end:].lstrip()
    if before.endswith("{") and after.startswith(","):  # {"key", value}
        return True
    if before.endswith("[") and after.startswith("]"):  # j["key"]
        return True
    if re.search(r"(\.(contains|value|at)|add_subcommand|got_subcommand|benchEntry|want|edit)\($", before):
        return True
    return False

def literals(text):
    for number, line in enumerate(text.splitlines(), 1):
        code = line.split("//", 1)[0] if not line.lstrip().startswith("#include") else ""
        for m in re.finditer(r'"([A-Za-z0-9_./]+)"', code):
            yield number, line, m

def scan(files):
    found = []
    for f in files:
        for number, line, m in literals(f.read_text(errors="replace")):
            value = m.group(1)
            if value not in values:
                continue
            if value in generic:
                continue
            if uses_as_name(line, m.start(), m.end()) and "/" not in value and "." not in value:
                continue
            found.append(f"{f.relative_to(root)}:{number}: \"{value}\" is io::paths::{values[value]}")
    return found

files = [p for d in ("core", "app", "views") for p in (root / d).rglob("*") if p.suffix in (".cpp", ".h") and p != header]
if "--self" in sys.argv:
    with tempfile.TemporaryDirectory() as tmp:
        root = pathlib.Path(tmp)
        planted = root / "planted.cpp"
        planted.write_text('auto p = seq / "processed/object_pose_solver/poses_o.npy";  // a second spelling\n'
                           '// "processed/object_pose_solver/poses_o.npy" in a comment is prose\n'
                           'j = {{"segmentation", rle}};\n')
        hits = scan([planted])
    print("\n".join(hits) or "the planted literal was not found")
    sys.exit(0 if len(hits) == 1 else 1)
hits = scan(files)
for h in hits:
    print(h)
print(f"{len(files)} files, {len(values)} layout names, {len(hits)} written again outside {header.relative_to(root)}")
sys.exit(1 if hits else 0)
