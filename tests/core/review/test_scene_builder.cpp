// The 3D view's content: the rig, meshes and hand topology of the annotated fixture, and a
// frame's fused cloud (inside the table volume, coarse sparser than fine) with the poses of
// that frame.
#include <QtTest>

#include "review/scene_builder.h"
#include "test_review_fixture.h"

using namespace hocap;

class TestSceneBuilder : public QObject {
  Q_OBJECT
 private slots:
  void setupHasRigMeshesAndHands();
  void frameHasCloudAndPoses();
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

QTEST_GUILESS_MAIN(TestSceneBuilder)
#include "test_scene_builder.moc"
