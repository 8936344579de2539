// readBopScene on scene files from elsewhere: image ids, object ids and values of another type
// are FormatErrors naming the file (std::stoi threw out_of_range for a long id and took "12abc"
// for 12; get<int> wrapped an obj_id of 2^32 + 1 to 1).
#include <QtTest>

#include "export/bop.h"
#include "io/format_error.h"
#include "test_support.h"

using namespace hocap;
namespace fs = std::filesystem;

class TestBopScene : public QObject {
  Q_OBJECT
 private slots:
  void hostileSceneFilesRefused_data();
  void hostileSceneFilesRefused();
};

namespace {

const char* kCamera = R"({"%1": {"cam_K": [600, 0, 320, 0, 600, 240, 0, 0, 1], "depth_scale": %2}})";
const char* kGt = R"({"%1": [{"obj_id": %2, "cam_R_m2c": [1, 0, 0, 0, 1, 0, 0, 0, 1], "cam_t_m2c": [0, 0, %3]}]})";

}  // namespace

void TestBopScene::hostileSceneFilesRefused_data() {
  QTest::addColumn<QString>("camera");
  QTest::addColumn<QString>("gt");
  QTest::addColumn<QString>("file");  // the file the error must name
  QTest::addColumn<QString>("words");
  const QString cam = QString(kCamera).arg("0", "1.0"), gt = QString(kGt).arg("0", "1", "500");
  QTest::newRow("image id past int") << QString(kCamera).arg("99999999999", "1.0") << gt << "scene_camera.json" << "99999999999";
  QTest::newRow("image id 12abc") << QString(kCamera).arg("12abc", "1.0") << gt << "scene_camera.json" << "12abc";
  QTest::newRow("negative image id") << cam << QString(kGt).arg("-4", "1", "500") << "scene_gt.json" << "-4";
  QTest::newRow("obj_id 2^32+1") << cam << QString(kGt).arg("0", "4294967297", "500") << "scene_gt.json" << "obj_id";
  QTest::newRow("depth_scale as text") << QString(kCamera).arg("0", "\"x\"") << gt << "scene_camera.json" << "number";
  QTest::newRow("translation 1e400") << cam << QString(kGt).arg("0", "1", "1e400") << "scene_gt.json" << "1e400";
  QTest::newRow("gt not a list") << cam << R"({"0": 5})" << "scene_gt.json" << "";
  QTest::newRow("deep nesting") << cam << QString(100000, '[') + QString(100000, ']') << "scene_gt.json" << "nests deeper";
}

void TestBopScene::hostileSceneFilesRefused() {
  QFETCH(QString, camera);
  QFETCH(QString, gt);
  QFETCH(QString, file);
  QFETCH(QString, words);
  test::TempDir dir("bop-scene");
  test::writeText(dir.path() / "scene_camera.json", camera.toStdString());
  test::writeText(dir.path() / "scene_gt.json", gt.toStdString());
  try {
    exporting::readBopScene(dir.path());
    QFAIL("read");
  } catch (const io::FormatError& e) {
    QCOMPARE(e.file(), dir.path() / file.toStdString());
    QVERIFY2(QString(e.what()).contains(words), e.what());
  }
}

QTEST_APPLESS_MAIN(TestBopScene)
#include "test_bop_scene.moc"
