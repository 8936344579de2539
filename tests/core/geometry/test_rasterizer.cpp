// The rasteriser's depth equals the analytic depth of a plane and of a sphere; labels follow
// the z-buffer; textures map through UVs; triangles crossing the near plane are clipped.
#include <QtTest>

#include "geometry/rasterizer.h"
#include "test_geometry_support.h"

using namespace hocap;

class TestRasterizer : public QObject {
  Q_OBJECT
 private slots:
  void planeDepthIsAnalytic();
  void sphereDepthIsAnalytic();
  void nearerSurfaceWins();
  void textureThroughUvs();
  void nearPlaneClipping();
};

void TestRasterizer::planeDepthIsAnalytic() {
  // A plane tilted about x, at 0.9 m: depth z(u,v) from the ray-plane intersection.
  const auto cam = test::d455Camera();
  const auto sq = test::square(3.0f);
  geometry::RenderMesh mesh{&sq.vertices, &sq.faces};
  mesh.world_from_object.linear() = geometry::rotationFromAxisAngle({0.4, 0, 0});
  mesh.world_from_object.translation() << 0.02, -0.01, 0.9;
  geometry::Rasterizer r(cam);
  r.draw(mesh);
  const Eigen::Vector3d n = mesh.world_from_object.linear().col(2);
  const Eigen::Vector3d p0 = mesh.world_from_object.translation();
  double worst = 0;
  int covered = 0;
  for (int v = 0; v < 480; v += 7)
    for (int u = 0; u < 640; u += 7) {
      const Eigen::Vector3d ray = cam.unprojectCam(u, v, 1.0);
      const double z = n.dot(p0) / n.dot(ray);  // ray has z = 1, so t is the depth
      const float got = r.depth().at<float>(v, u);
      QVERIFY(got > 0);
      worst = std::max(worst, std::abs(got - z));
      ++covered;
    }
  QVERIFY2(worst < 1e-5, qPrintable(QString::number(worst)));
  QVERIFY(covered > 5000);
  QCOMPARE(cv::countNonZero(r.labels()), 640 * 480);
}

void TestRasterizer::sphereDepthIsAnalytic() {
  const auto cam = test::d455Camera();
  const auto sphere = test::uvSphere(0.1f, 200, 400);
  geometry::RenderMesh mesh{&sphere.vertices, &sphere.faces};
  mesh.world_from_object.translation() << 0.03, 0.02, 0.6;
  mesh.label = 3;
  geometry::Rasterizer r(cam);
  r.draw(mesh);
  const Eigen::Vector3d c = mesh.world_from_object.translation();
  double worst = 0;
  int inside = 0, hits = 0;
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      const Eigen::Vector3d d = cam.unprojectCam(u, v, 1.0);  // ray x = t d, t = depth
      const double a = d.dot(d), b = -2 * d.dot(c), cc = c.dot(c) - 0.01;
      const double disc = b * b - 4 * a * cc;
      const float got = r.depth().at<float>(v, u);
      if (disc < 0) continue;
      const double z = (-b - std::sqrt(disc)) / (2 * a);
      // Near the rim a chord's few microns of sag grow without bound along the grazing ray:
      // compare where the surface faces the camera within 60 degrees.
      const Eigen::Vector3d normal = (z * d - c).normalized();
      if (std::abs(normal.dot(d.normalized())) < 0.5) continue;
      ++inside;
      if (got > 0) {
        ++hits;
        worst = std::max(worst, std::abs(got - z));
      }
    }
  QVERIFY(inside > 10000);
  QCOMPARE(hits, inside);
  QVERIFY2(worst < 2e-5, qPrintable(QString::number(worst)));  // 20 microns
  QCOMPARE(int(r.labels().at<std::uint8_t>(240, 320)), 3);
  const cv::Mat mm = r.depthMillimetres();
  QCOMPARE(mm.type(), CV_16UC1);
  QVERIFY(std::abs(int(mm.at<std::uint16_t>(240, 320)) - std::lround(r.depth().at<float>(240, 320) * 1000)) <= 0);
}

void TestRasterizer::nearerSurfaceWins() {
  const auto cam = test::d455Camera();
  const auto sq = test::square(0.2f);
  geometry::Rasterizer r(cam);
  geometry::RenderMesh far{&sq.vertices, &sq.faces};
  far.world_from_object.translation() << 0, 0, 1.0;
  far.label = 1;
  geometry::RenderMesh nearer = far;
  nearer.world_from_object.translation() << 0.05, 0, 0.8;
  nearer.label = 5;
  r.draw(nearer);
  r.draw(far);  // drawn second, but behind
  const auto p = cam.projectWorld({0.05, 0, 0.8});
  QCOMPARE(int(r.labels().at<std::uint8_t>(int(p->y()), int(p->x()))), 5);
  QVERIFY(std::abs(r.depth().at<float>(int(p->y()), int(p->x())) - 0.8f) < 1e-6f);
  const auto q = cam.projectWorld({-0.09, 0, 1.0});
  QCOMPARE(int(r.labels().at<std::uint8_t>(int(q->y()), int(q->x()))), 1);
}

void TestRasterizer::textureThroughUvs() {
  const auto cam = test::d455Camera();
  auto sq = test::square(0.4f);
  const std::vector<Eigen::Vector2f> uvs{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  cv::Mat tex(64, 64, CV_8UC3, cv::Scalar(0, 0, 255));                    // red...
  tex(cv::Rect(0, 0, 64, 32)).setTo(cv::Scalar(255, 0, 0));               // ...blue top half (v > 0.5)
  geometry::RenderMesh mesh{&sq.vertices, &sq.faces};
  mesh.uvs = &uvs;
  mesh.texture = &tex;
  mesh.world_from_object.translation() << 0, 0, 1.0;
  geometry::Rasterizer r(cam);
  r.draw(mesh);
  // Object +y (v = 1, the texture's top row) is image down, since the camera's y points down.
  const auto top = cam.projectWorld({0, 0.15, 1.0}), bottom = cam.projectWorld({0, -0.15, 1.0});
  QCOMPARE(r.color().at<cv::Vec3b>(int(top->y()), int(top->x())), cv::Vec3b(255, 0, 0));
  QCOMPARE(r.color().at<cv::Vec3b>(int(bottom->y()), int(bottom->x())), cv::Vec3b(0, 0, 255));
}

void TestRasterizer::nearPlaneClipping() {
  // A floor square running from behind the camera to 2 m ahead: only its visible part is drawn.
  const auto cam = test::d455Camera();
  const auto sq = test::square(4.0f);
  geometry::RenderMesh mesh{&sq.vertices, &sq.faces};
  mesh.world_from_object.linear() = geometry::rotationFromAxisAngle({M_PI / 2, 0, 0});  // into the x-z plane
  mesh.world_from_object.translation() << 0, 0.3, 0;
  geometry::Rasterizer r(cam, 0.05);
  r.draw(mesh);
  double minDepth = 10;
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u)
      if (const float d = r.depth().at<float>(v, u); d > 0) minDepth = std::min(minDepth, double(d));
  QVERIFY(cv::countNonZero(r.labels()) > 640 * 100);  // the lower part of the image sees the floor
  QVERIFY(minDepth >= 0.05 - 1e-9);
  QCOMPARE(int(r.labels().at<std::uint8_t>(10, 320)), 0);  // nothing above the horizon
}

QTEST_GUILESS_MAIN(TestRasterizer)
#include "test_rasterizer.moc"
