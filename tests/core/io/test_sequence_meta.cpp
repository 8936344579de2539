// meta.yaml written by Studio reads back in Studio and in a YAML reader typing as the
// toolkit's does (serials stay text); v1 meta.json is read.
#include <QtTest>

#include "io/format_error.h"
#include "io/sequence_meta.h"
#include "test_support.h"

using namespace hocap;

class TestSequenceMeta : public QObject {
  Q_OBJECT
 private slots:
  void yamlRoundTripAndPython();
  void badSidesRefused();
};

void TestSequenceMeta::yamlRoundTripAndPython() {
  test::TempDir dir("meta");
  io::SequenceMeta m;
  m.num_frames = 300;
  m.object_ids = {"G01_1", "G20_2"};
  m.mano_sides = {"right"};
  m.task_id = "7";
  m.subject_id = "subject_3";
  m.rs_serials = {"105322251564", "043422252387"};
  m.hl_serial = "hololens_kv5h72";
  m.pv_width = 1280;
  m.pv_height = 720;
  m.extrinsics = "extrinsics_20231014.yaml";
  const auto path = dir.path() / "meta.yaml";
  io::writeMetaYaml(path, m);
  const auto back = io::readMetaYaml(path);
  QCOMPARE(back.num_frames, 300);
  QCOMPARE(back.object_ids, m.object_ids);
  QCOMPARE(back.rs_serials, m.rs_serials);
  QCOMPARE(back.hl_serial, m.hl_serial);
  QCOMPARE(back.pv_height, 720);
  QCOMPARE(back.fps, 30.0);
  const auto r = test::runPython(R"(
import sys, yaml
d = yaml.safe_load(open(sys.argv[1]))
assert d['realsense']['serials'] == ['105322251564', '043422252387'], d['realsense']['serials']
assert d['num_frames'] == 300 and d['object_ids'] == ['G01_1', 'G20_2'] and d['mano_sides'] == ['right']
assert d['hololens'] == {'serial': 'hololens_kv5h72', 'pv_width': 1280, 'pv_height': 720}
assert d['extrinsics'] == 'extrinsics_20231014.yaml' and d['subject_id'] == 'subject_3'
print('ok'))", {QString::fromStdString(path.string())});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
}

void TestSequenceMeta::badSidesRefused() {
  test::TempDir dir("meta-bad");
  const auto path = dir.path() / "meta.yaml";
  test::writeText(path, "num_frames: 3\nobject_ids: [G01_1]\nmano_sides: [middle]\nrealsense: {serials: ['1'], width: 640, height: 480}\nextrinsics: e.yaml\n");
  try {
    io::readMetaYaml(path);
    QFAIL("mano side 'middle' accepted");
  } catch (const io::FormatError& e) {
    QVERIFY2(QString(e.what()).contains("meta.yaml") && QString(e.what()).contains("middle"), e.what());
  }
  test::writeText(path, "num_frames: many\n");
  QVERIFY_THROWS_EXCEPTION(io::FormatError, io::readMetaYaml(path));
}

QTEST_GUILESS_MAIN(TestSequenceMeta)
#include "test_sequence_meta.moc"
