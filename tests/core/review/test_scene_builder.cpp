// The 3D view's content: the rig, meshes and hand topology of the annotated fixture, and a
// frame's fused cloud (inside the table volume, coarse sparser than fine) with the poses of
// that frame.
#include <QTemporaryDir>
#include <QtTest>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "review/scene_builder.h"
#include "test_review_fixture.h"

namespace fs = std::filesystem;
using namespace hocap;

class TestSceneBuilder : public QObject {
  Q_OBJECT
 private slots:
  void setupHasRigMeshesAndHands();
  void frameHasCloudAndPoses();
  void hostileColourLeavesThePointsGrey();
};

void TestSceneBuilder::setupHasRigMeshesAndHands() {
  io::Problems problems;
  const auto data = testing::openAnnotated(problems);
  QVERIFY(data);
  const auto setup = review::buildSceneSetup(*data, &problems);
  QCOMPARE(setup.cameras.size(), std::size_t(9));
  QVERIFY(setup.cameras.back().hololens);
  QCOMPARE(setup.cameras[0].serial, data->camera(0).serial);
  // RealSense rig around the table, a metre or so from its centre.
  const double d = setup.cameras[0].world_from_cam.translation().norm();
  QVERIFY(d > 0.3 && d < 3.0);
  QCOMPARE(setup.objects.size(), data->sequence().objects.size());
  for (const auto& o : setup.objects) QVERIFY(o.mesh.faces.size() > 100);
  // The hand model's triangles (the stand-in MANO of the synthetic dataset root).
  QVERIFY(data->meshes());
  QVERIFY(setup.hand_faces[0].size() > 1000);
  QCOMPARE(setup.hand_faces[0].size(), data->meshes()->handFaces(0).size());
  QCOMPARE(setup.hand_faces[1].size(), data->meshes()->handFaces(1).size());
}

void TestSceneBuilder::frameHasCloudAndPoses() {
  io::Problems problems;
  const auto data = testing::openAnnotated(problems);
  const auto coarse = review::buildSceneFrame(*data, 7, review::CloudDetail::Coarse);
  const auto fine = review::buildSceneFrame(*data, 7, review::CloudDetail::Fine);
  QCOMPARE(coarse.frame, 7);
  QVERIFY(coarse.points.size() > 1000);
  QVERIFY(fine.points.size() > 2 * coarse.points.size());
  QCOMPARE(coarse.rgb.size(), coarse.points.size());
  const auto box = geometry::hocapWorkVolume();
  for (const auto& p : coarse.points) QVERIFY(box.contains(p.cast<double>()));
  QCOMPARE(coarse.world_from_object.size(), data->sequence().objects.size());
  for (const auto& pose : coarse.world_from_object) QVERIFY(pose.has_value());
  QCOMPARE(coarse.hand_vertices[0].size(), std::size_t(778));
  QVERIFY(coarse.world_from_hololens.has_value());
  // Points near an object: its pose puts its mesh where the depth cloud sees it.
  const auto& pose = *coarse.world_from_object[0];
  int near = 0;
  for (const auto& p : coarse.points) near += (p.cast<double>() - pose.translation()).norm() < 0.08;
  QVERIFY2(near > 20, qPrintable(QString::number(near)));
}

// A colour image whose JPEG header claims 40000 x 40000: refused before the decoder allocates
// (at half size, as this reads it, OpenCV made a 1.2 GB image of garbage), the view's points
// kept, in grey.
void TestSceneBuilder::hostileColourLeavesThePointsGrey() {
  QTemporaryDir tmp;
  const fs::path src = testing::annotatedSequence();
  const fs::path root = fs::path(tmp.path().toStdString()) / "root";
  fs::copy(src.parent_path().parent_path(), root, fs::copy_options::recursive);
  const fs::path seq = root / src.parent_path().filename() / src.filename();
  io::Problems problems;
  const auto data = review::ReviewData::open(seq, {}, problems);
  QVERIFY(data);
  std::vector<uchar> jpg;
  cv::imencode(".jpg", cv::Mat(16, 16, CV_8UC3, cv::Scalar(1, 2, 3)), jpg);
  for (std::size_t i = 2; i + 9 < jpg.size(); ++i)
    if (jpg[i] == 0xFF && jpg[i + 1] == 0xC0) jpg[i + 5] = jpg[i + 7] = 0x9C, jpg[i + 6] = jpg[i + 8] = 0x40;  // 40000
  for (const auto& cam : data->sequence().realsense)
    std::ofstream(seq / cam.serial / "color_000007.jpg", std::ios::binary).write(reinterpret_cast<const char*>(jpg.data()), static_cast<std::streamsize>(jpg.size()));
  const auto frame = review::buildSceneFrame(*data, 7, review::CloudDetail::Coarse);
  QVERIFY(frame.points.size() > 1000);
  QCOMPARE(frame.rgb.size(), frame.points.size());
  for (const auto& c : frame.rgb) QVERIFY(c == (std::array<std::uint8_t, 3>{160, 160, 160}));
}

QTEST_GUILESS_MAIN(TestSceneBuilder)
#include "test_scene_builder.moc"
