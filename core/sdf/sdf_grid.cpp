#include "sdf/sdf_grid.h"

namespace hocap::sdf {

Eigen::Vector3d SdfGrid::gradient(const Eigen::Vector3d& p) const {
  Eigen::Vector3d g;
  sampleWithGradient(p, g);
  return g;
}

double SdfGrid::sampleWithGradient(const Eigen::Vector3d& p, Eigen::Vector3d& gradOut) const {
  // The same cell choice as sample(): the derivative of its trilinear cell, zero along axes
  // where p was clamped, plus the derivative of the distance to the box.
  double g[3];
  const double out = clampToBox(p.data(), g);
  int i[3];
  double t[3];
  bool clamped[3];
  const Eigen::Vector3d hi = boxMax();
  for (int a = 0; a < 3; ++a) {
    i[a] = std::clamp(static_cast<int>(std::floor(g[a])), 0, dims[a] - 2);
    t[a] = g[a] - i[a];
    clamped[a] = p[a] < origin[a] || p[a] > hi[a];
  }
  auto v = [&](int dx, int dy, int dz) { return static_cast<double>(at(i[0] + dx, i[1] + dy, i[2] + dz)); };
  Eigen::Vector3d grad = Eigen::Vector3d::Zero();
  double value = 0;
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) {
        const double wx = dx ? t[0] : 1 - t[0], wy = dy ? t[1] : 1 - t[1], wz = dz ? t[2] : 1 - t[2];
        const double sx = dx ? 1 : -1, sy = dy ? 1 : -1, sz = dz ? 1 : -1;
        const double f = v(dx, dy, dz);
        grad.x() += sx * wy * wz * f;
        grad.y() += wx * sy * wz * f;
        grad.z() += wx * wy * sz * f;
        value += wx * wy * wz * f;
      }
  grad /= voxel;
  for (int a = 0; a < 3; ++a)
    if (clamped[a]) grad[a] = 0;
  if (out > 0) {
    const Eigen::Vector3d q = p.cwiseMax(origin).cwiseMin(hi);
    grad += (p - q) / out;
  }
  gradOut = grad;
  return value + out;
}

}  // namespace hocap::sdf
