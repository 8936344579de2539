// SE(3) helpers: HO-Cap's xyzw 7-vectors, axis-angle, interpolation, look-at.
#include <QtTest>

#include "geometry/se3.h"

using namespace hocap;

class TestSe3 : public QObject {
  Q_OBJECT
 private slots:
  void xyzwRoundTrip();
  void axisAngle();
  void interpolation();
  void lookAtFacesTarget();
};

void TestSe3::xyzwRoundTrip() {
  const double v[7] = {0, 0, std::sqrt(0.5), std::sqrt(0.5), 0.1, 0.2, 0.3};  // 90 deg about z
  const auto t = geometry::fromXyzwT(std::span<const double, 7>(v, 7));
  QVERIFY((t * Eigen::Vector3d(1, 0, 0) - Eigen::Vector3d(0.1, 1.2, 0.3)).norm() < 1e-12);
  double out[7];
  geometry::toXyzwT(t, std::span<double, 7>(out, 7));
  for (int i = 0; i < 7; ++i) QVERIFY(std::abs(out[i] - v[i]) < 1e-12);
}

void TestSe3::axisAngle() {
  const Eigen::Vector3d aa(0.3, -0.2, 1.1);
  const Eigen::Matrix3d r = geometry::rotationFromAxisAngle(aa);
  QVERIFY((geometry::axisAngleFromRotation(r) - aa).norm() < 1e-12);
  QVERIFY(std::abs(geometry::rotationAngle(Eigen::Matrix3d::Identity(), r) - aa.norm()) < 1e-12);
  QVERIFY(geometry::rotationFromAxisAngle(Eigen::Vector3d::Zero()).isIdentity());
}

void TestSe3::interpolation() {
  Eigen::Isometry3d a = Eigen::Isometry3d::Identity(), b = Eigen::Isometry3d::Identity();
  b.linear() = geometry::rotationFromAxisAngle({0, 0, 1.0});
  b.translation() << 1, 2, 3;
  const auto m = geometry::interpolate(a, b, 0.5);
  QVERIFY(std::abs(geometry::rotationAngle(a.linear(), m.linear()) - 0.5) < 1e-12);
  QVERIFY((m.translation() - Eigen::Vector3d(0.5, 1, 1.5)).norm() < 1e-12);
}

void TestSe3::lookAtFacesTarget() {
  const auto m = geometry::lookAt({1, 1, 1}, {0, 0, 0});
  QVERIFY((m.linear().col(2) - Eigen::Vector3d(-1, -1, -1).normalized()).norm() < 1e-12);
  QVERIFY(m.linear().col(1).z() < 0);  // image y points down in the Z-up world
  QVERIFY(std::abs(m.linear().determinant() - 1) < 1e-12);
}

QTEST_GUILESS_MAIN(TestSe3)
#include "test_se3.moc"
