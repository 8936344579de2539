// Recordings that other people and programs wrote, each with one hostile file, given to the
// commands a user runs on them (`hocap info --deep`, `hocap run`, `hocap export`): every one
// ends in an exit code (2 naming the file where the command reads it), never a signal, within
// 10 s and 2 GiB of memory. The files are the ones issue 25 found breaking the readers.
#include <QProcess>
#include <QtTest>

#include "test_support.h"

using namespace hocap;
using hocap::test::qs;

namespace {

// Python that damages one file of a copy of the shared v2 tree: argv[1] the root, argv[2] the
// recording. Each writes the file byte for byte, as a hostile writer would.
const char* const kHelpers = R"PY(
import io, json, struct, sys, zipfile
from pathlib import Path
import numpy as np
root, seq = Path(sys.argv[1]), Path(sys.argv[2])
serial = "105322251564"
# Two clicks per object, so that `hocap run` gets past segment into the readers of later stages.
studio = seq / "processed/studio"
studio.mkdir(parents=True, exist_ok=True)
(studio / "prompts.json").write_text(json.dumps({"objects": {
    o: [{"serial": serial, "frame": 0, "points": [[150 + 200 * i, 150, 1], [160 + 200 * i, 160, 1]]}]
    for i, o in enumerate(["G01_1", "G20_2"])}}))

def npy_header(descr, shape):
    d = "{'descr': '%s', 'fortran_order': False, 'shape': %s, }" % (descr, shape)
    d += " " * (63 - (10 + len(d)) % 64) + "\n"
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(d)) + d.encode()

def relabel(member, raw):
    # The label file of frame 0 with one member replaced by raw npy bytes.
    path = seq / serial / "label_000000.npz"
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as out:
        for k, v in arrays.items():
            b = io.BytesIO(); np.save(b, v)
            out.writestr(k + ".npy", raw if k == member else b.getvalue())
    path.write_bytes(buf.getvalue())
)PY";

// What each command must say of the file it reads: exit 2 naming it, or (a view it can do
// without, as the contract lets every command but info) carry on and name it in a warning.
enum Expect : unsigned {
  InfoExit2 = 1, RunExit2 = 2, ExportExit2 = 4,  // exit 2, the file named
  RunNames = 8, ExportNames = 16,                 // the file named, any clean exit
};

struct Hostile {
  const char* name;
  const char* python;   // the damage, after kHelpers
  const char* file;     // the file the messages must name (relative to the root)
  unsigned expect;      // Expect flags
};

const Hostile kHostile[] = {
    {"label U dtype overflow", "relabel('obj_class_names', npy_header('<U2305843009213693952', '(2,)'))",
     "subject_1/20231025_165502/105322251564/label_000000.npz", InfoExit2 | ExportExit2},
    {"label U0 dtype", "relabel('obj_class_names', npy_header('<U0', '(2,)'))",
     "subject_1/20231025_165502/105322251564/label_000000.npz", InfoExit2 | ExportExit2},
    {"label seg_mask 2^32+4 rows", "relabel('seg_mask', npy_header('|u1', '(4294967300, 1)') + b'\\0' * 8)",
     "subject_1/20231025_165502/105322251564/label_000000.npz", InfoExit2 | ExportExit2},
    {"intrinsics fx .nan",
     "p = root / 'calibration/intrinsics' / (serial + '.yaml'); p.write_text(p.read_text().replace('fx: ', 'fx: .nan #', 1))",
     "calibration/intrinsics/105322251564.yaml", InfoExit2 | RunNames | ExportNames},
    {"meta serial ../../etc",
     "p = seq / 'meta.yaml'; p.write_text(p.read_text().replace(\"'105322251564'\", \"'../../etc'\"))",
     "subject_1/20231025_165502/meta.yaml", InfoExit2 | RunExit2 | ExportExit2},
    {"poses_o U dtype overflow", "(seq / 'poses_o.npy').write_bytes(npy_header('<U2305843009213693952', '(2, 3, 7)'))",
     "subject_1/20231025_165502/poses_o.npy", InfoExit2 | ExportExit2},
    {"color image header 60000x60000",
     "(seq / serial / 'color_000000.jpg').write_bytes(b'\\xff\\xd8\\xff\\xc0\\x00\\x11\\x08' + struct.pack('>HH', 60000, 60000)"
     " + b'\\x03\\x01\\x22\\x00\\x02\\x11\\x01\\x03\\x11\\x01' + b'\\xff\\xd9')",
     "subject_1/20231025_165502/105322251564/color_000000.jpg", InfoExit2},
    {"constraints 100000 brackets",
     "p = seq / 'processed/studio/constraints.json'; p.parent.mkdir(parents=True, exist_ok=True); p.write_text('[' * 100000 + ']' * 100000)",
     "subject_1/20231025_165502/processed/studio/constraints.json", RunExit2},
    {"constraints 1e400",
     "p = seq / 'processed/studio/constraints.json'; p.parent.mkdir(parents=True, exist_ok=True);"
     " p.write_text('{\"objects\": {\"G01_1\": [{\"frame\": 1e400, \"world_from_object\": [0,0,0,1,0,0,0]}]}}')",
     "subject_1/20231025_165502/processed/studio/constraints.json", RunExit2},
    {"prompts frame 4294967295",
     "p = seq / 'processed/studio/prompts.json'; p.parent.mkdir(parents=True, exist_ok=True);"
     " p.write_text(json.dumps({'objects': {'G01_1': [{'serial': serial, 'frame': 4294967295, 'points': [[1, 2, 1]]}]}}))",
     "subject_1/20231025_165502/processed/studio/prompts.json", RunExit2},
    {"prompts absent [0, 2^31)",
     "p = seq / 'processed/studio/prompts.json'; p.parent.mkdir(parents=True, exist_ok=True);"
     " p.write_text(json.dumps({'objects': {}, 'absent': {'G01_1': [[0, 2147483648]]}}))",
     "subject_1/20231025_165502/processed/studio/prompts.json", RunExit2},
    {"prompts object id ../x",
     "p = seq / 'processed/studio/prompts.json'; p.parent.mkdir(parents=True, exist_ok=True);"
     " p.write_text(json.dumps({'objects': {'../../x': [{'serial': serial, 'frame': 0, 'points': [[1, 2, 1]]}]}}))",
     "subject_1/20231025_165502/processed/studio/prompts.json", RunExit2},
    {"mesh face index 99", "(root / 'models/G01_1/cleaned_mesh_10000.obj').write_text('v 0 0 0\\nv 1 0 0\\nv 0 1 0\\nf 1 2 99\\n')",
     "models/G01_1/cleaned_mesh_10000.obj", RunExit2},
};

struct Outcome {
  bool finished = false;  // within the time limit
  bool crashed = false;   // ended by a signal
  int exitCode = -1;
  QString output;
};

// Runs the CLI under a 2 GiB address-space limit (the 2 GiB of memory of the oracle; the
// program's libraries fit well inside it) and a 10 s time limit.
Outcome runLimited(const QStringList& args) {
  QProcess p;
  QStringList shell{"-c", "ulimit -v 2097152; exec \"$0\" \"$@\"", QStringLiteral(HOCAP_CLI)};
  shell += args;
  p.start("/bin/bash", shell);
  Outcome o;
  o.finished = p.waitForFinished(10000);
  if (!o.finished) {
    p.kill();
    p.waitForFinished(2000);
  }
  o.crashed = p.exitStatus() == QProcess::CrashExit;
  o.exitCode = p.exitCode();
  o.output = QString::fromUtf8(p.readAllStandardOutput() + p.readAllStandardError());
  // bash reports a signal of the exec'd program as 128 + the signal.
  if (o.exitCode > 128) o.crashed = true;
  return o;
}

}  // namespace

class TestHostileRecordings : public QObject {
  Q_OBJECT
 private slots:
  void commandsEndCleanly_data();
  void commandsEndCleanly();
};

void TestHostileRecordings::commandsEndCleanly_data() {
  QTest::addColumn<int>("index");
  for (int i = 0; i < static_cast<int>(std::size(kHostile)); ++i) QTest::newRow(kHostile[i].name) << i;
}

void TestHostileRecordings::commandsEndCleanly() {
  QFETCH(int, index);
  const Hostile& h = kHostile[index];
  test::TempDir tmp("hostile");
  const auto root = test::copyTree(test::sharedTree("v2"), tmp.path() / "root");
  const auto seq = test::sequenceIn(root);
  const auto damage = test::runPython(QString(kHelpers) + "\n" + h.python + "\n", {qs(root), qs(seq)});
  QVERIFY2(damage.exitCode == 0, qPrintable(damage.err));
  const QString file = QString::fromStdString((root / h.file).string());

  const auto check = [&](const char* what, const Outcome& o, bool exit2, bool names) {
    const QString said = QString(what) + " -> exit " + QString::number(o.exitCode) + ":\n" + o.output.left(3000);
    QVERIFY2(o.finished, qPrintable(QString(what) + ": still running after 10 s"));
    QVERIFY2(!o.crashed && o.exitCode >= 0 && o.exitCode <= 2, qPrintable(said));
    if (exit2) QVERIFY2(o.exitCode == 2, qPrintable(said));
    if (exit2 || names) QVERIFY2(o.output.contains(file), qPrintable("expected " + file + " named by " + said));
  };
  check("info --deep", runLimited({"info", qs(seq), "--deep"}), h.expect & InfoExit2, false);
  // The pipeline reads prompts, constraints and meshes too; the export the annotations.
  check("run", runLimited({"run", qs(seq), "--stages", "segment,object-init", "--threads", "2"}), h.expect & RunExit2,
        h.expect & RunNames);
  check("export", runLimited({"export", qs(seq), "--format", "hocap", "--out", qs(tmp.path() / "export")}),
        h.expect & ExportExit2, h.expect & ExportNames);
}

QTEST_GUILESS_MAIN(TestHostileRecordings)
#include "test_hostile_recordings.moc"
