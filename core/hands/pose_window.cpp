#include "hands/pose_window.h"

#include <Eigen/Geometry>
#include <cmath>

namespace hocap::hands {
namespace {

Eigen::Quaterniond rotationOf(const Pose51& p) {
  const Eigen::Vector3d r = p.head<3>();
  const double angle = r.norm();
  if (angle < 1e-12) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, r / angle));
}

}  // namespace

std::vector<std::optional<Pose51>> windowMeanPoses(const std::vector<std::optional<Pose51>>& poses, const PoseWindow& window) {
  const int n = static_cast<int>(poses.size());
  std::vector<std::optional<Pose51>> out(poses.size());
  for (int f = 0; f < n; ++f) {
    if (!poses[static_cast<std::size_t>(f)]) continue;
    const Pose51& centre = *poses[static_cast<std::size_t>(f)];
    const Eigen::Quaterniond qc = rotationOf(centre);
    Eigen::Vector4d qsum = Eigen::Vector4d::Zero();
    Pose51 sum = Pose51::Zero();
    double wsum = 0;
    auto add = [&](int g) {
      const Pose51& p = *poses[static_cast<std::size_t>(g)];
      const double d = g - f, w = std::exp(-0.5 * d * d / (window.sigma * window.sigma));
      Eigen::Quaterniond q = rotationOf(p);
      if (q.dot(qc) < 0) q.coeffs() *= -1;  // q and -q are one rotation
      qsum += w * q.coeffs();
      sum += w * p;
      wsum += w;
    };
    add(f);
    for (int g = f - 1; g >= std::max(0, f - window.radius) && poses[static_cast<std::size_t>(g)]; --g) add(g);
    for (int g = f + 1; g <= std::min(n - 1, f + window.radius) && poses[static_cast<std::size_t>(g)]; ++g) add(g);
    Pose51 mean = sum / wsum;
    Eigen::Quaterniond q;
    q.coeffs() = qsum.normalized();
    const Eigen::AngleAxisd aa(q);
    // Of the axis-angles of that rotation, the one nearest the frame's own: the fit's
    // temporal tie compares axis-angles coordinate by coordinate.
    const Eigen::Vector3d r1 = aa.angle() * aa.axis(), r2 = (aa.angle() - 2 * M_PI) * aa.axis();
    mean.head<3>() = (r1 - centre.head<3>()).norm() <= (r2 - centre.head<3>()).norm() ? r1 : r2;
    out[static_cast<std::size_t>(f)] = mean;
  }
  return out;
}

}  // namespace hocap::hands
