// Depth to points: a rendered sphere's points lie on the sphere; views fuse in the world frame
// and the voxel grid thins them; masks select; the work volume crops.
#include <QtTest>

#include "geometry/depth_points.h"
#include "geometry/rasterizer.h"
#include "test_geometry_support.h"

using namespace hocap;

class TestDepthPoints : public QObject {
  Q_OBJECT
 private slots:
  void renderedSphereBackProjectsOntoSphere();
};

void TestDepthPoints::renderedSphereBackProjectsOntoSphere() {
  const auto sphere = test::uvSphere(0.08f, 120, 240);
  const Eigen::Vector3d centre(0.05, -0.02, 0.15);
  std::vector<cv::Mat> depths, masks;
  std::vector<geometry::DepthView> views;
  for (int i = 0; i < 4; ++i) {
    const double a = i * M_PI / 2 + 0.3;
    const auto cam = test::d455Camera(geometry::lookAt({0.9 * std::cos(a), 0.7 * std::sin(a), 0.7}, centre));
    geometry::Rasterizer r(cam);
    geometry::RenderMesh mesh{&sphere.vertices, &sphere.faces};
    mesh.world_from_object.translation() = centre;
    mesh.label = 2;
    r.draw(mesh);
    depths.push_back(r.depthMillimetres());
    masks.push_back(r.labels().clone());
  }
  for (int i = 0; i < 4; ++i) views.push_back({&depths[static_cast<std::size_t>(i)], &masks[static_cast<std::size_t>(i)], 2, {}});
  for (int i = 0; i < 4; ++i) {
    const double a = i * M_PI / 2 + 0.3;
    views[static_cast<std::size_t>(i)].camera = test::d455Camera(geometry::lookAt({0.9 * std::cos(a), 0.7 * std::sin(a), 0.7}, centre));
  }
  const auto one = geometry::depthToPoints(views[0]);
  QVERIFY(one.size() > 3000);
  double worst = 0;
  for (const auto& p : one) worst = std::max(worst, std::abs((p.cast<double>() - centre).norm() - 0.08));
  QVERIFY2(worst < 0.0015, qPrintable(QString::number(worst)));  // millimetre quantisation of depth
  const auto fused = geometry::fuseViews(views, 0.0);
  const auto thinned = geometry::fuseViews(views, 0.005);
  QVERIFY(fused.size() > 4 * 3000);
  QVERIFY(thinned.size() < fused.size() / 5);
  QVERIFY(thinned.size() > 300);  // a sphere's surface in 5 mm voxels
  for (const auto& p : thinned) QVERIFY(std::abs((p.cast<double>() - centre).norm() - 0.08) < 0.005);
  // A mask value that is not there selects nothing; the crop removes points outside it.
  views[0].mask_value = 4;
  QVERIFY(geometry::depthToPoints(views[0]).empty());
  const geometry::AlignedBox tiny{{0, 0, 0}, {0.01, 0.01, 0.01}};
  QVERIFY(geometry::fuseViews(views, 0.0, tiny).empty());
}

QTEST_GUILESS_MAIN(TestDepthPoints)
#include "test_depth_points.moc"
