// The built-in initialisation finds an object's pose from its points alone, from any
// starting orientation: the Stanford bunny (opencv-doc), placed at random.
#include <QtTest>
#include <algorithm>
#include <random>

#include "geometry/se3.h"
#include "objects/global_init.h"
#include "sdf/sdf_bake.h"
#include "synth/object_catalog.h"

using namespace hocap;

class TestGlobalInit : public QObject {
  Q_OBJECT
 private slots:
  void findsRandomPoses();
  void tooFewPointsIsAFailure();
};

void TestGlobalInit::findsRandomPoses() {
  // Skipped only where opencv-doc's bunny is not installed; any other failure is a failure.
  const auto kinds = synth::availableObjectKinds();
  if (std::find(kinds.begin(), kinds.end(), "bunny") == kinds.end()) QSKIP("opencv-doc's bunny.ply is not installed (packaging/setup.sh installs it)");
  const synth::SynthObject bunny = synth::makeSynthObject("bunny", 0);
  const auto grid = sdf::bakeSdf(bunny.mesh);
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g(0, 1);
  for (int trial = 0; trial < 4; ++trial) {
    Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
    truth.linear() = geometry::rotationFromAxisAngle(Eigen::Vector3d(g(rng), g(rng), g(rng)));
    truth.translation() = Eigen::Vector3d(0.1 * g(rng), 0.1 * g(rng), 0.2);
    // The side a ring of cameras above the table sees: points whose normal is not facing down.
    std::vector<Eigen::Vector3f> points;
    for (std::size_t i = 0; i < bunny.mesh.vertices.size(); ++i) {
      const Eigen::Vector3d n = truth.linear() * bunny.mesh.normals[i].cast<double>();
      if (n.z() < -0.3) continue;
      points.push_back((truth * bunny.mesh.vertices[i].cast<double>() + 0.0005 * Eigen::Vector3d(g(rng), g(rng), g(rng))).cast<float>());
    }
    const auto r = objects::globalInitialise(points, grid);
    QVERIFY2(r.ok, r.reason.c_str());
    const double rot = geometry::rotationAngle(r.world_from_object.linear(), truth.linear()) * 180 / M_PI;
    const double trans = (r.world_from_object.translation() - truth.translation()).norm() * 1000;
    QVERIFY2(rot < 3 && trans < 3, qPrintable(QString("trial %1: %2 deg %3 mm").arg(trial).arg(rot).arg(trans)));
  }
}

void TestGlobalInit::tooFewPointsIsAFailure() {
  sdf::SdfGrid grid;
  grid.origin = Eigen::Vector3d::Zero();
  grid.voxel = 0.01;
  grid.dims = Eigen::Vector3i(2, 2, 2);
  grid.values.assign(8, 0.f);
  const auto r = objects::globalInitialise({}, grid);
  QVERIFY(!r.ok);
  QVERIFY(!r.reason.empty());
}

QTEST_GUILESS_MAIN(TestGlobalInit)
#include "test_global_init.moc"
