// Calibration files: YAML written so the toolkit's reader keeps serials as text; quoted and
// unquoted serials read; the world frame from tag_1; clear errors for bad values.
#include <QtTest>

#include "io/calibration.h"
#include "io/format_error.h"
#include "io/yaml_fields.h"
#include "test_support.h"

using namespace hocap;

class TestCalibration : public QObject {
  Q_OBJECT
 private slots:
  void intrinsicsRoundTripAndPythonReadsSerialAsText();
  void extrinsicsWorldFromTag1();
  void extrinsicsRoundTrip();
  void unquotedAndIntegerSerialsMatch();
  void nonNumericValueNamesKeyAndLine();
  void nonRigidMatrixRefusedOrReported();
  void missingFileNamed();
  void hostileIntrinsicsRefused_data();
  void hostileIntrinsicsRefused();
  void hostileExtrinsicsRefused_data();
  void hostileExtrinsicsRefused();
};

static io::CameraIntrinsics sampleIntrinsics() {
  io::CameraIntrinsics c;
  c.serial = "043422252387";
  c.color = {640, 480, 607.123456789012, 606.5, 321.25, 239.75, {0.1, -0.2, 0, 0, 0.05}};
  c.depth = c.color;
  c.depth2color = {1, 0, 0, 0.015, 0, 1, 0, 0, 0, 0, 1, 0};
  return c;
}

void TestCalibration::intrinsicsRoundTripAndPythonReadsSerialAsText() {
  test::TempDir dir("intr");
  const auto path = dir.path() / "043422252387.yaml";
  io::writeIntrinsicsYaml(path, sampleIntrinsics());
  const auto back = io::readIntrinsicsYaml(path);
  QCOMPARE(QString::fromStdString(back.serial), QStringLiteral("043422252387"));
  QCOMPARE(back.color.fx, 607.123456789012);  // exact: 17 significant digits written
  QCOMPARE(back.color.coeffs.size(), std::size_t{5});
  QCOMPARE(back.depth2color[3], 0.015);
  const Eigen::Matrix3d K = back.color.K();
  QCOMPARE(K(0, 2), 321.25);
  QCOMPARE(K(2, 2), 1.0);
  // PyYAML, like the toolkit's ruamel, would make an unquoted 043422252387 an int.
  const auto r = test::runPython(R"(
import sys, yaml
d = yaml.safe_load(open(sys.argv[1]))
assert d['serial'] == '043422252387', repr(d['serial'])
assert d['color']['fx'] == 607.123456789012 and d['color']['width'] == 640
print('ok'))", {QString::fromStdString(path.string())});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
}

void TestCalibration::extrinsicsWorldFromTag1() {
  // Camera at world (0.5, 0, 0.8); master at world (0, 1, 1), both rotated; tag_1 = master_from_world.
  Eigen::Isometry3d worldFromMaster = Eigen::Isometry3d::Identity();
  worldFromMaster.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  worldFromMaster.translation() = Eigen::Vector3d(0, 1, 1);
  Eigen::Isometry3d worldFromCam = Eigen::Isometry3d::Identity();
  worldFromCam.linear() = Eigen::AngleAxisd(-1.2, Eigen::Vector3d(0, 1, 0)).toRotationMatrix();
  worldFromCam.translation() = Eigen::Vector3d(0.5, 0, 0.8);
  io::Extrinsics e;
  e.rs_master = "105322251564";
  e.entries = {{"105322251564", io::toRigid34(Eigen::Isometry3d::Identity())},
               {"037522251142", io::toRigid34(worldFromMaster.inverse() * worldFromCam)},
               {"tag_1", io::toRigid34(worldFromMaster.inverse())}};
  const auto got = e.worldFromCam("037522251142");
  QVERIFY(got.has_value());
  QVERIFY((got->matrix() - worldFromCam.matrix()).cwiseAbs().maxCoeff() < 1e-12);
  QVERIFY((e.worldFromCam("105322251564")->translation() - Eigen::Vector3d(0, 1, 1)).norm() < 1e-12);
  QVERIFY(!e.worldFromCam("999").has_value());
}

void TestCalibration::extrinsicsRoundTrip() {
  test::TempDir dir("extr");
  io::Extrinsics e;
  e.rs_master = "105322251564";
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() << 0.1, -0.2, 0.3;
  e.entries = {{"105322251564", io::toRigid34(Eigen::Isometry3d::Identity())}, {"043422252387", io::toRigid34(t)},
               {"tag_0", io::toRigid34(t)}, {"tag_1", io::toRigid34(t.inverse())}};
  const auto path = dir.path() / "extrinsics_20231014.yaml";
  io::writeExtrinsicsYaml(path, e);
  const auto back = io::readExtrinsicsYaml(path);
  QCOMPARE(back.entries.size(), std::size_t{4});
  QCOMPARE(QString::fromStdString(back.entries[1].first), QStringLiteral("043422252387"));
  QVERIFY(back.entries[1].second == e.entries[1].second);  // bit-exact doubles
  const auto r = test::runPython(R"(
import sys, yaml, numpy as np
d = yaml.safe_load(open(sys.argv[1]))
assert d['rs_master'] == '105322251564'
assert '043422252387' in d['extrinsics'], list(d['extrinsics'])
m = np.array(d['extrinsics']['043422252387']).reshape(3, 4)
assert abs(m[0, 3] - 0.1) < 1e-15 and abs(np.linalg.det(m[:, :3]) - 1) < 1e-12
print('ok'))", {QString::fromStdString(path.string())});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
}

void TestCalibration::unquotedAndIntegerSerialsMatch() {
  QVERIFY(io::serialsMatch("043422252387", "43422252387"));
  QVERIFY(io::serialsMatch("043422252387", "043422252387"));
  QVERIFY(!io::serialsMatch("043422252387", "043422252388"));
  QVERIFY(!io::serialsMatch("hololens_kv5h72", "hololens"));
  test::TempDir dir("extr-int");
  const auto path = dir.path() / "e.yaml";
  test::writeText(path,
                  "rs_master: 105322251564\nextrinsics:\n"
                  "  105322251564: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0]\n"
                  "  43422252387: [1, 0, 0, 0.5, 0, 1, 0, 0, 0, 0, 1, 0]\n"
                  "  tag_1: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0]\n");
  const auto e = io::readExtrinsicsYaml(path);
  const auto* m = e.find("043422252387");
  QVERIFY(m);
  QCOMPARE((*m)(0, 3), 0.5);
}

void TestCalibration::nonNumericValueNamesKeyAndLine() {
  test::TempDir dir("intr-bad");
  const auto path = dir.path() / "037522251142.yaml";
  io::writeIntrinsicsYaml(path, sampleIntrinsics());
  auto text = test::readText(path);
  text.replace(text.find("fy: "), 4, "fy: abc #");
  test::writeText(path, text);
  try {
    io::readIntrinsicsYaml(path);
    QFAIL("non-numeric fy accepted");
  } catch (const io::FormatError& e) {
    const QString what = e.what();
    QVERIFY2(what.contains("037522251142.yaml") && what.contains("color.fy") && what.contains("abc") && what.contains("line"),
             qPrintable(what));
  }
}

void TestCalibration::nonRigidMatrixRefusedOrReported() {
  test::TempDir dir("extr-rigid");
  const auto path = dir.path() / "e.yaml";
  test::writeText(path,
                  "rs_master: '105322251564'\nextrinsics:\n"
                  "  '105322251564': [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0]\n"
                  "  '037522251142': [2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0]\n"
                  "  tag_1: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0]\n");
  QVERIFY_THROWS_EXCEPTION(io::FormatError, io::readExtrinsicsYaml(path));
  io::Problems problems;
  const auto e = io::readExtrinsicsYaml(path, &problems);
  QCOMPARE(problems.size(), std::size_t{1});
  QVERIFY(QString::fromStdString(problems[0].message).contains("037522251142"));
  QVERIFY(QString::fromStdString(problems[0].message).contains("not a rigid transform"));
  QVERIFY(e.find("105322251564") && !e.find("037522251142"));
  // A reflection is not a rigid transform either.
  io::Rigid34 m = io::toRigid34(Eigen::Isometry3d::Identity());
  m(2, 2) = -1;
  QVERIFY(io::rigidTransformProblem(m).has_value());
}

void TestCalibration::missingFileNamed() {
  try {
    io::readManoBetasYaml("/nonexistent/calibration/mano/subject_9.yaml");
    QFAIL("missing file accepted");
  } catch (const io::FormatError& e) {
    QVERIFY2(QString(e.what()).contains("subject_9.yaml") && QString(e.what()).contains("missing"), e.what());
  }
}

// Each value that would pass as a number yet poison every later step (a NaN focal length passes
// "fx <= 0"), or size an allocation, names the file and the key.
void TestCalibration::hostileIntrinsicsRefused_data() {
  QTest::addColumn<QString>("from");  // text of sampleIntrinsics' YAML to replace
  QTest::addColumn<QString>("to");
  QTest::addColumn<QString>("words");
  QTest::newRow("fx .nan") << "fx: " << "fx: .nan #" << "color.fx: expected a finite number";
  QTest::newRow("fy .inf") << "fy: " << "fy: .inf #" << "color.fy: expected a finite number";
  QTest::newRow("ppx -.inf") << "ppx: " << "ppx: -.Inf #" << "color.ppx: expected a finite number";
  QTest::newRow("fx zero") << "fx: " << "fx: 0 #" << "focal lengths must be positive";
  QTest::newRow("fy negative") << "fy: " << "fy: -600 #" << "focal lengths must be positive";
  QTest::newRow("width zero") << "width: 640" << "width: 0" << "must be positive";
  QTest::newRow("width absurd") << "width: 640" << "width: 1000000" << "1000000x480";
  QTest::newRow("height past int") << "height: 480" << "height: 4294967296" << "expected an integer";
  QTest::newRow("too many coeffs") << "coeffs: [" << "coeffs: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, " << "at most 14";
  QTest::newRow("depth2color not a rotation") << "depth2color: [1" << "depth2color: [3" << "depth2color is not a rigid transform";
  QTest::newRow("depth2color nan") << "depth2color: [1" << "depth2color: [.nan" << "depth2color[0]: expected a finite number";
  QTest::newRow("deep nesting") << "depth2color: [1" << "depth2color: [" + QString(100000, '[') << "nests too deep";
}

void TestCalibration::hostileIntrinsicsRefused() {
  QFETCH(QString, from);
  QFETCH(QString, to);
  QFETCH(QString, words);
  test::TempDir dir("intr-hostile");
  const auto path = dir.path() / "105322251225.yaml";
  io::writeIntrinsicsYaml(path, sampleIntrinsics());
  auto text = test::readText(path);
  const auto at = text.find(from.toStdString());
  QVERIFY(at != std::string::npos);
  text.replace(at, static_cast<std::size_t>(from.size()), to.toStdString());
  test::writeText(path, text);
  try {
    io::readIntrinsicsYaml(path);
    QFAIL(qPrintable("accepted: " + to.left(80)));
  } catch (const io::FormatError& e) {
    QCOMPARE(e.file(), path);
    QVERIFY2(QString(e.what()).contains(words), e.what());
  }
}

// v1 JSON intrinsics and v2 YAML extrinsics: the same rules.
void TestCalibration::hostileExtrinsicsRefused_data() {
  QTest::addColumn<QString>("name");
  QTest::addColumn<QString>("text");
  QTest::addColumn<QString>("words");
  const QString stream = R"({"width": %1, "height": 480, "fx": %2, "fy": 600, "ppx": 320, "ppy": 240, "coeffs": [0, 0, 0, 0, 0]})";
  const QString intr = R"({"serial": "1", "color": %1, "depth": %2, "depth2color": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0]})";
  QTest::newRow("json width zero") << "1_640x480.json" << intr.arg(stream.arg(0).arg(600), stream.arg(640).arg(600)) << "must be positive";
  QTest::newRow("json fx 1e400") << "1_640x480.json" << intr.arg(stream.arg(640).arg("1e400"), stream.arg(640).arg(600)) << "1e400";
  QTest::newRow("json width text") << "1_640x480.json" << intr.arg(stream.arg("\"640\"").arg(600), stream.arg(640).arg(600))
                                   << "color.width: expected an integer";
  QTest::newRow("json width wraps") << "1_640x480.json" << intr.arg(stream.arg("4294967936").arg(600), stream.arg(640).arg(600))
                                    << "color.width: expected an integer";
  QTest::newRow("json nested") << "1_640x480.json" << QString(100000, '[') << "nests deeper";
  const QString extr = "rs_master: '1'\nextrinsics:\n  '1': [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0]\n  tag_1: [%1]\n";
  QTest::newRow("yaml tag_1 nan") << "e.yaml" << extr.arg(".nan, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0") << "expected a finite number";
  QTest::newRow("yaml tag_1 scaled") << "e.yaml" << extr.arg("2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0") << "not a rigid transform";
  QTest::newRow("yaml tag_1 not a list") << "e.yaml" << extr.arg("1, 2") << "expected 12 numbers";
  QTest::newRow("yaml deep nesting") << "e.yaml" << "rs_master: '1'\nextrinsics: " + QString(100000, '[') << "nests too deep";
}

void TestCalibration::hostileExtrinsicsRefused() {
  QFETCH(QString, name);
  QFETCH(QString, text);
  QFETCH(QString, words);
  test::TempDir dir("calib-hostile");
  const auto path = dir.path() / name.toStdString();
  test::writeText(path, text.toStdString());
  try {
    if (name.endsWith(".json")) io::readIntrinsicsJson(path);
    else io::readExtrinsicsYaml(path);
    QFAIL(qPrintable("accepted: " + text.left(80)));
  } catch (const io::FormatError& e) {
    QCOMPARE(e.file(), path);
    QVERIFY2(QString(e.what()).contains(words), e.what());
  }
}

QTEST_GUILESS_MAIN(TestCalibration)
#include "test_calibration.moc"
