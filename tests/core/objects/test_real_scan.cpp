// SdfTracker on a real range scan, not on our own renders: opencv-doc's parasaurolophus model
// against the Mian scene rs1 (a laser scan with other objects and clutter, millimetres). The
// reference alignment is found the way a user would without us (point-pair features, then
// ICP, tested here too); the tracker started 5 deg / 1 cm off it must return to it.
#include <QtTest>
#include <filesystem>
#include <random>

#include "geometry/se3.h"
#include "io/mesh_io.h"
#include "objects/scan_registration.h"
#include "objects/sdf_tracker.h"
#include "sdf/sdf_bake.h"

using namespace hocap;

namespace {
const std::filesystem::path kData = "/usr/share/doc/opencv-doc/examples/surface_matching/data";

io::TriangleMesh inMetres(io::TriangleMesh m) {
  for (auto& v : m.vertices) v *= 0.001f;
  return m;
}

// The model file's origin lies 0.7 m from its geometry (it was cut from a scan); an object's
// frame at its centre, as HO-Cap's meshes have it, makes "5 deg off" a turn about the object
// and not a 6 cm swing.
Eigen::Vector3d boxCentre(const io::TriangleMesh& m) {
  Eigen::AlignedBox3f box;
  for (const auto& v : m.vertices) box.extend(v);
  return box.center().cast<double>();
}
}  // namespace

class TestRealScan : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void registrationFindsTheModel();
  void trackerReturnsFromFiveDegreesAndOneCentimetre();

 private:
  io::TriangleMesh model_, scene_;
  objects::ScanRegistration reference_;
};

void TestRealScan::initTestCase() {
  if (!std::filesystem::exists(kData / "rs1_normals.ply")) QSKIP("opencv-doc's surface_matching data is not installed");
  const auto asFiled = inMetres(io::loadMesh(kData / "parasaurolophus_6700.ply"));
  const Eigen::Vector3d centre = boxCentre(asFiled);
  model_ = asFiled;
  for (auto& v : model_.vertices) v -= centre.cast<float>();
  scene_ = inMetres(io::loadMesh(kData / "rs1_normals.ply"));
  QElapsedTimer timer;
  timer.start();
  // Registered in the file's frame, as OpenCV's own sample does: the detector's pose
  // clustering is not invariant to where the model's origin lies, and finds this scene's
  // parasaurolophus from the file's frame. Then re-expressed in the centred frame.
  reference_ = objects::registerToScan(asFiled, scene_);
  reference_.world_from_object = reference_.world_from_object * Eigen::Translation3d(centre);
  qInfo("registration: %lld ms, %d candidates, %.3f of the model on the scan", timer.elapsed(), reference_.candidates,
        reference_.inlier_fraction);
}

void TestRealScan::registrationFindsTheModel() {
  QVERIFY(reference_.found);
  // The scan sees one side of the model: a good alignment puts a third of its vertices within
  // 2 mm of the scan; the wrong candidates reach about a tenth.
  QVERIFY2(reference_.inlier_fraction > 0.3, qPrintable(QString::number(reference_.inlier_fraction)));
}

void TestRealScan::trackerReturnsFromFiveDegreesAndOneCentimetre() {
  QVERIFY(reference_.found);
  const auto crop = objects::cropToModelBox(scene_.vertices, model_, reference_.world_from_object, 1.5);
  QVERIFY2(crop.size() > 1000, qPrintable(QString::number(crop.size())));
  QElapsedTimer timer;
  timer.start();
  // The model is open along 28% of its edges (holes where the scanner saw nothing), so the
  // field is unsigned: a guessed sign would put false zeros across the holes.
  const auto grid = sdf::bakeSdf(model_);
  QVERIFY(!grid.is_signed);
  qInfo("bake: %lld ms, %d x %d x %d", timer.elapsed(), grid.dims.x(), grid.dims.y(), grid.dims.z());
  objects::SdfTracker tracker(grid);
  std::mt19937_64 rng(21);
  std::normal_distribution<double> g(0, 1);
  for (int trial = 0; trial < 6; ++trial) {
    const Eigen::Vector3d axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    Eigen::Isometry3d start = reference_.world_from_object;
    start.linear() = Eigen::AngleAxisd(5 * M_PI / 180, axis) * start.linear();
    start.translation() += 0.01 * Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const auto r = tracker.track(crop, start, std::nullopt);
    QVERIFY2(r.ok, r.reason.c_str());
    const double deg = geometry::rotationAngle(r.world_from_object.linear(), reference_.world_from_object.linear()) * 180 / M_PI;
    const double mm = (r.world_from_object.translation() - reference_.world_from_object.translation()).norm() * 1000;
    qInfo("trial %d: %.3f deg, %.3f mm from the ICP alignment; rms %.2f mm over %d of %zu points, %d iterations", trial, deg, mm,
          r.rms_sdf_m * 1000, r.points, crop.size(), r.iterations);
    QVERIFY2(deg < 1.0 && mm < 2.0, qPrintable(QString("trial %1: %2 deg, %3 mm").arg(trial).arg(deg).arg(mm)));
  }
}

QTEST_GUILESS_MAIN(TestRealScan)
#include "test_real_scan.moc"
