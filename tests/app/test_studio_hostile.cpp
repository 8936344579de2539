// The review window on a recording with hostile files (issue 25), under Xvfb: a label npz whose
// obj_class_names declares the dtype <U2305843009213693952, constraints.json of 100,000 nested
// brackets, prompts.json with frame 4294967295, and a mask PNG whose header claims
// 40000 x 30000 (OpenCV's decoder threw a cv::Exception out of the brush's paint path). The
// window opens, lists each file in its Problems dock, the rest of the recording stays usable,
// and `hocap-studio SEQ --screenshot` exits 0 printing the problems it lists.
#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>
#include <filesystem>

#include "annotation_controller.h"
#include "camera_grid.h"
#include "camera_tile.h"
#include "main_window.h"
#include "test_support.h"

namespace fs = std::filesystem;
using hocap::studio::AnnotationController;
using hocap::studio::MainWindow;

namespace {

// argv: sequence, serial of the damaged view, an object id, the mask file to write.
const char* const kDamage = R"PY(
import io, json, struct, sys, zipfile, zlib
from pathlib import Path
import numpy as np
seq, serial, obj, mask = Path(sys.argv[1]), sys.argv[2], sys.argv[3], Path(sys.argv[4])

def npy_header(descr, shape):
    d = "{'descr': '%s', 'fortran_order': False, 'shape': %s, }" % (descr, shape)
    d += " " * (63 - (10 + len(d)) % 64) + "\n"
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(d)) + d.encode()

label = seq / serial / "label_000000.npz"
with np.load(label) as z:
    arrays = {k: z[k] for k in z.files}
assert "obj_class_names" in arrays, arrays.keys()
buf = io.BytesIO()
with zipfile.ZipFile(buf, "w") as out:
    for k, v in arrays.items():
        b = io.BytesIO()
        np.save(b, v)
        out.writestr(k + ".npy", npy_header("<U2305843009213693952", "(2,)") if k == "obj_class_names" else b.getvalue())
label.write_bytes(buf.getvalue())

studio = seq / "processed/studio"
studio.mkdir(parents=True, exist_ok=True)
(studio / "constraints.json").write_text("[" * 100000 + "]" * 100000)
(studio / "prompts.json").write_text(json.dumps({"objects": {obj: [{"serial": serial, "frame": 4294967295, "points": [[1, 2, 1]]}]}}))

def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
mask.parent.mkdir(parents=True, exist_ok=True)
mask.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 40000, 30000, 8, 0, 0, 0, 0))
                 + chunk(b"IDAT", zlib.compress(b"\0" * 64)) + chunk(b"IEND", b""))
)PY";

struct Damaged {
  fs::path seq;
  fs::path mask;  // view 0's mask of frame 0, as the brush reads it
};

// A copy of the annotated fixture (dataset root and sequence) with the four hostile files.
Damaged damagedCopy(const QTemporaryDir& tmp) {
  const fs::path src = hocap::test::sequenceIn(fs::path(HOCAP_TEST_DATA) / "annotated_a");
  const fs::path root = fs::path(tmp.path().toStdString()) / "root";
  fs::copy(src.parent_path().parent_path(), root, fs::copy_options::recursive);
  Damaged d;
  d.seq = root / src.parent_path().filename() / src.filename();
  hocap::io::Problems problems;
  const auto data = hocap::review::ReviewData::open(d.seq, {}, problems);
  if (!data || data->sequence().objects.empty()) return {};
  const std::string serial = data->camera(0).serial;
  d.mask = data->maskDir() / serial / "mask" / "mask_000000.png";
  const auto r = hocap::test::runPython(kDamage, {hocap::test::qs(d.seq), QString::fromStdString(serial),
                                                  QString::fromStdString(data->sequence().objects.front().id), hocap::test::qs(d.mask)});
  if (r.exitCode != 0) qWarning("damage failed: %s", qPrintable(r.err));
  return r.exitCode == 0 ? d : Damaged{};
}

bool listed(const MainWindow& w, const std::string& fileEnd, const std::string& what = {}) {
  for (const auto& p : w.problems())
    if (p.file.size() >= fileEnd.size() && p.file.compare(p.file.size() - fileEnd.size(), fileEnd.size(), fileEnd) == 0 &&
        p.message.find(what) != std::string::npos)
      return true;
  return false;
}

QString problemList(const MainWindow& w) {
  QString out;
  for (const auto& p : w.problems()) out += QString::fromStdString("\n  " + p.file + " (" + std::to_string(p.frame) + "): " + p.message);
  return out;
}

}  // namespace

class TestStudioHostile : public QObject {
  Q_OBJECT
 private slots:
  void opensListsAndStaysUsable();
  void screenshotExitsZeroAndPrintsTheProblems();
};

void TestStudioHostile::opensListsAndStaysUsable() {
  QTemporaryDir tmp;
  const Damaged d = damagedCopy(tmp);
  QVERIFY(!d.seq.empty());
  MainWindow w(nullptr, false);
  w.show();
  w.openSequence(QString::fromStdString(d.seq.string()));
  QVERIFY(QTest::qWaitFor([&] { return w.currentFrame() == 0; }, 60000));
  // The damaged view says what is wrong; the other feeds show.
  QVERIFY2(w.grid()->tile(0)->error().contains("label_000000.npz"), qPrintable(w.grid()->tile(0)->error()));
  int fine = 0;
  for (int v = 1; v < w.grid()->tileCount(); ++v) fine += !w.grid()->tile(v)->image().isNull();
  QCOMPARE(fine, w.grid()->tileCount() - 1);
  QVERIFY2(QTest::qWaitFor([&] { return listed(w, "label_000000.npz") && listed(w, "constraints.json") && listed(w, "prompts.json"); }, 10000),
           qPrintable(problemList(w)));

  // The brush reads the mask it paints on: its header is refused (listed), a press still paints.
  w.annotation()->setMode(AnnotationController::Mode::Brush);
  QVERIFY2(QTest::qWaitFor([&] { return listed(w, d.mask.filename().string(), "40000x30000"); }, 10000), qPrintable(problemList(w)));
  auto* tile = w.grid()->tile(0);
  emit tile->pointerPressed(0, QPointF(0.5, 0.5), Qt::LeftButton, Qt::NoModifier);
  emit tile->pointerMoved(0, QPointF(0.52, 0.5), Qt::LeftButton);
  emit tile->pointerReleased(0, QPointF(0.52, 0.5), Qt::LeftButton);
  QVERIFY(QTest::qWaitFor([&] { return !tile->overlay().isNull(); }, 10000));

  // The rest of the recording: the next frame shows in every feed.
  w.annotation()->setMode(AnnotationController::Mode::Review);
  w.stepBy(1);
  QVERIFY(QTest::qWaitFor([&] { return w.currentFrame() == 1; }, 20000));
  QVERIFY2(w.grid()->tile(0)->error().isEmpty(), qPrintable(w.grid()->tile(0)->error()));
}

void TestStudioHostile::screenshotExitsZeroAndPrintsTheProblems() {
  QTemporaryDir tmp;
  const Damaged d = damagedCopy(tmp);
  QVERIFY(!d.seq.empty());
  const QString png = tmp.filePath("shot.png");
  QProcess p;
  auto env = QProcessEnvironment::systemEnvironment();
  env.insert("XDG_CONFIG_HOME", tmp.filePath("config"));
  p.setProcessEnvironment(env);
  p.start(QStringLiteral(HOCAP_STUDIO), {QString::fromStdString(d.seq.string()), QStringLiteral("--screenshot"), png});
  QVERIFY(p.waitForFinished(180000));
  const QString err = QString::fromUtf8(p.readAllStandardError());
  QCOMPARE(p.exitStatus(), QProcess::NormalExit);
  QVERIFY2(p.exitCode() == 0, qPrintable(err));
  QVERIFY(!QImage(png).isNull());
  for (const char* file : {"label_000000.npz", "processed/studio/constraints.json", "processed/studio/prompts.json"}) {
    bool found = false;
    for (const auto& line : err.split('\n')) found |= line.startsWith("hocap-studio: problem: ") && line.contains(file);
    QVERIFY2(found, qPrintable(QString(file) + " not listed in:\n" + err));
  }
}

QTEST_MAIN(TestStudioHostile)
#include "test_studio_hostile.moc"
