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
  void namesThatLeaveTheDatasetRefused_data();
  void namesThatLeaveTheDatasetRefused();
  void absurdCountsRefused_data();
  void absurdCountsRefused();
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

// The names meta.yaml gives become path parts (calibration/intrinsics/<serial>.yaml,
// models/<id>/): each one that is not a single file name names meta.yaml and the name.
void TestSequenceMeta::namesThatLeaveTheDatasetRefused_data() {
  QTest::addColumn<QString>("text");
  QTest::addColumn<QString>("words");
  const QString tail = "realsense: {serials: [%1], width: 640, height: 480}\n";
  const QString head = "num_frames: 3\nobject_ids: [%1]\nmano_sides: [right]\n";
  QTest::newRow("serial ../../etc") << head.arg("G01_1") + tail.arg("'../../etc'") + "extrinsics: e.yaml\n" << "../../etc";
  QTest::newRow("serial with a slash") << head.arg("G01_1") + tail.arg("'a/b'") + "extrinsics: e.yaml\n" << "a/b";
  QTest::newRow("serial ..") << head.arg("G01_1") + tail.arg("'..'") + "extrinsics: e.yaml\n" << "..";
  QTest::newRow("hololens serial") << head.arg("G01_1") + tail.arg("'1'") + "hololens: {serial: ../hl, pv_width: 0, pv_height: 0}\nextrinsics: e.yaml\n"
                                   << "../hl";
  QTest::newRow("object id") << head.arg("'../G01_1'") + tail.arg("'1'") + "extrinsics: e.yaml\n" << "../G01_1";
  QTest::newRow("subject id") << head.arg("G01_1") + tail.arg("'1'") + "subject_id: ../../subject_1\nextrinsics: e.yaml\n" << "../../subject_1";
  QTest::newRow("extrinsics") << head.arg("G01_1") + tail.arg("'1'") + "extrinsics: ../../../etc/e.yaml\n" << "../../../etc/e.yaml";
  QTest::newRow("absolute extrinsics") << head.arg("G01_1") + tail.arg("'1'") + "extrinsics: /etc/passwd\n" << "/etc/passwd";
}

void TestSequenceMeta::namesThatLeaveTheDatasetRefused() {
  QFETCH(QString, text);
  QFETCH(QString, words);
  test::TempDir dir("meta-names");
  const auto path = dir.path() / "meta.yaml";
  test::writeText(path, text.toStdString());
  try {
    io::readMetaYaml(path);
    QFAIL(qPrintable("accepted: " + text));
  } catch (const io::FormatError& e) {
    QCOMPARE(e.file(), path);
    QVERIFY2(QString(e.what()).contains(words) && QString(e.what()).contains("file name"), e.what());
  }
  // The v1 meta.json the same way.
  const auto json = dir.path() / "meta.json";
  test::writeText(json, R"({"num_frames": 3, "object_ids": ["G01_1"], "mano_sides": ["right"],
    "realsense": {"serials": ["../../etc"], "width": 640, "height": 480},
    "calibration": {"mano": "subject_1", "extrinsics": "extrinsics_20231014"}})");
  QVERIFY_THROWS_EXCEPTION(io::FormatError, io::readMetaJson(json));
}

// Counts every per-frame array and image is sized by: refused before anything is allocated.
void TestSequenceMeta::absurdCountsRefused_data() {
  QTest::addColumn<QString>("text");
  QTest::addColumn<QString>("words");
  const QString rest = "object_ids: [G01_1]\nmano_sides: [right]\nextrinsics: e.yaml\n";
  QTest::newRow("two billion frames") << "num_frames: 2000000000\nrealsense: {serials: ['1'], width: 640, height: 480}\n" + rest
                                      << "num_frames 2000000000";
  QTest::newRow("frames past int") << "num_frames: 4294967296\nrealsense: {serials: ['1'], width: 640, height: 480}\n" + rest
                                   << "num_frames";
  QTest::newRow("huge width") << "num_frames: 3\nrealsense: {serials: ['1'], width: 100000, height: 480}\n" + rest << "100000x480";
  QTest::newRow("negative pv size") << "num_frames: 3\nrealsense: {serials: ['1'], width: 640, height: 480}\n"
                                       "hololens: {serial: hl, pv_width: -5, pv_height: 720}\n" + rest << "-5x720";
}

void TestSequenceMeta::absurdCountsRefused() {
  QFETCH(QString, text);
  QFETCH(QString, words);
  test::TempDir dir("meta-counts");
  const auto path = dir.path() / "meta.yaml";
  test::writeText(path, text.toStdString());
  try {
    io::readMetaYaml(path);
    QFAIL(qPrintable("accepted: " + text));
  } catch (const io::FormatError& e) {
    QCOMPARE(e.file(), path);
    QVERIFY2(QString(e.what()).contains(words), e.what());
  }
}

QTEST_GUILESS_MAIN(TestSequenceMeta)
#include "test_sequence_meta.moc"
