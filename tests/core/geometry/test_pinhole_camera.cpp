// Pinhole camera: projection and back-projection are inverses; P = K [R|t] agrees.
#include <QtTest>

#include "test_geometry_support.h"

using namespace hocap;

class TestPinholeCamera : public QObject {
  Q_OBJECT
 private slots:
  void projectUnprojectRoundTrip();
  void projectionMatrixAgrees();
  void frustum();
};

void TestPinholeCamera::projectUnprojectRoundTrip() {
  const auto cam = test::d455Camera(geometry::lookAt({0.8, -0.6, 0.7}, {0, 0, 0.1}));
  for (double u : {0.0, 100.5, 321.3, 639.0})
    for (double v : {0.0, 242.1, 479.0})
      for (double z : {0.3, 1.0, 2.5}) {
        const Eigen::Vector3d w = cam.unprojectWorld(u, v, z);
        const auto p = cam.projectWorld(w);
        QVERIFY(p);
        QVERIFY(std::abs(p->x() - u) < 1e-9 && std::abs(p->y() - v) < 1e-9 && std::abs(p->z() - z) < 1e-12);
      }
  // The principal point lies on the optical axis.
  const Eigen::Vector3d onAxis = cam.center() + 1.3 * cam.viewDirection();
  const auto p = cam.projectWorld(onAxis);
  QVERIFY(std::abs(p->x() - 321.3) < 1e-9 && std::abs(p->y() - 242.1) < 1e-9);
  QVERIFY(!cam.projectWorld(cam.center() - cam.viewDirection()));  // behind
}

void TestPinholeCamera::projectionMatrixAgrees() {
  const auto cam = test::d455Camera(geometry::lookAt({-0.5, 0.9, 0.6}, {0.1, 0, 0}));
  const Eigen::Vector3d x(0.05, -0.1, 0.2);
  const Eigen::Vector3d h = cam.projectionMatrix() * x.homogeneous();
  const auto p = cam.projectWorld(x);
  QVERIFY(std::abs(h.x() / h.z() - p->x()) < 1e-9 && std::abs(h.y() / h.z() - p->y()) < 1e-9);
}

void TestPinholeCamera::frustum() {
  const auto cam = test::d455Camera();
  QVERIFY(cam.inFrustum({0, 0, 1}));
  QVERIFY(!cam.inFrustum({0, 0, 0.05}));   // nearer than near
  QVERIFY(!cam.inFrustum({0, 0, 11}));     // farther than far
  QVERIFY(!cam.inFrustum({2, 0, 1}));      // outside the image
}

QTEST_GUILESS_MAIN(TestPinholeCamera)
#include "test_pinhole_camera.moc"
