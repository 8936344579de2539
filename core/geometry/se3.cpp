#include "geometry/se3.h"

#include <algorithm>
#include <cmath>

namespace hocap::geometry {

Eigen::Isometry3d fromXyzwT(std::span<const double, 7> v) {
  const Eigen::Quaterniond q(v[3], v[0], v[1], v[2]);  // w first in the constructor
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = q.normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(v[4], v[5], v[6]);
  return t;
}

void toXyzwT(const Eigen::Isometry3d& pose, std::span<double, 7> out) {
  Eigen::Quaterniond q(pose.linear());
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // one of the two equal quaternions, w >= 0
  out[0] = q.x();
  out[1] = q.y();
  out[2] = q.z();
  out[3] = q.w();
  for (int i = 0; i < 3; ++i) out[static_cast<std::size_t>(4 + i)] = pose.translation()[i];
}

Eigen::Matrix3d rotationFromAxisAngle(const Eigen::Vector3d& axisAngle) {
  const double angle = axisAngle.norm();
  if (angle < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, axisAngle / angle).toRotationMatrix();
}

Eigen::Vector3d axisAngleFromRotation(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.axis() * aa.angle();
}

double rotationAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double c = ((a.transpose() * b).trace() - 1.0) / 2.0;
  return std::acos(std::clamp(c, -1.0, 1.0));
}

Eigen::Isometry3d interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double t) {
  const Eigen::Quaterniond qa(a.linear()), qb(b.linear());
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = qa.slerp(t, qb).toRotationMatrix();
  out.translation() = (1 - t) * a.translation() + t * b.translation();
  return out;
}

Eigen::Isometry3d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(up);
  if (x.norm() < 1e-9) x = z.unitOrthogonal();  // looking straight along up
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.linear().col(0) = x;
  m.linear().col(1) = y;
  m.linear().col(2) = z;
  m.translation() = eye;
  return m;
}

}  // namespace hocap::geometry
