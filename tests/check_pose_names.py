#!/usr/bin/env python3
"""Refuses a pose in a core/ header that is not named by its frames.

A pose is a transform from one frame to another, and the code names it so: `world_from_object`,
`camFromWorld`. A bare `Isometry3d pose` (or `T`, `a`, `start`, `prior`) is how two stages came
to disagree on which way a pose points. Every Isometry3d parameter and member declared in a core
header is checked; geometry/se3.h, whose helpers are frame-agnostic maths, is left out.

  check_pose_names.py SOURCE_DIR          exit 1 and a line per bare name
  check_pose_names.py SOURCE_DIR --self   shows that a planted `Isometry3d pose` is found
"""
import pathlib
import re
import sys
import tempfile

BARE = {"pose", "T", "t", "a", "b", "p", "q", "x", "m", "start", "prior", "previous", "init", "raw", "guess", "delta", "result"}
DECL = re.compile(r"(?:Eigen::)?(?:Isometry3d|Iso)\s*(?:const\s*)?&?\s*([A-Za-z_]\w*)\s*(?=[,;)=\[{])")

def strip_comments(text):
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    return re.sub(r"//[^\n]*", "", text)

def scan(files, root):
    found = []
    for f in files:
        text = strip_comments(f.read_text(errors="replace"))
        for m in DECL.finditer(text):
            if m.group(1) in BARE:
                line = text.count("\n", 0, m.start()) + 1
                found.append(f"{f.relative_to(root)}:{line}: a pose named '{m.group(1)}': name it by its frames (world_from_object, camFromWorld)")
    return found

root = pathlib.Path(sys.argv[1])
if "--self" in sys.argv:
    with tempfile.TemporaryDirectory() as tmp:
        t = pathlib.Path(tmp)
        (t / "planted.h").write_text("void track(const Eigen::Isometry3d& worldFromObject,\n           const Eigen::Isometry3d& pose);\n"
                                     "// Eigen::Isometry3d pose; in a comment is prose\n")
        hits = scan([t / "planted.h"], t)
    print("\n".join(hits) or "the planted pose was not found")
    sys.exit(0 if len(hits) == 1 else 1)
files = [p for p in (root / "core").rglob("*.h") if p.relative_to(root).as_posix() != "core/geometry/se3.h"]
hits = scan(files, root)
for h in hits:
    print(h)
print(f"{len(files)} core headers, {len(hits)} poses not named by their frames")
sys.exit(1 if hits else 0)
