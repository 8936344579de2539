#pragma once
// A signed distance field on a regular grid, sampled by the object tracker's SDF loss. The
// samplers are templated on the scalar so that Ceres can differentiate them (ceres::Jet).
#include <ceres/jet.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace hocap::sdf {

// The value of a scalar without its derivative part: to pick cells and clamp, never to compute.
inline double scalarPart(double v) { return v; }
template <typename T, int N>
double scalarPart(const ceres::Jet<T, N>& j) {
  return scalarPart(j.a);
}

struct SdfGrid {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // position of node (0, 0, 0), metres
  double voxel = 0;                                  // node spacing, metres
  Eigen::Vector3i dims = Eigen::Vector3i::Zero();    // nodes per axis, each >= 2 once baked
  std::vector<float> values;                         // signed metres, negative inside, x fastest
  // False when baked unsigned (an open mesh has no inside): values are then all >= 0 and
  // nothing is "inside" for interpenetration terms.
  bool is_signed = true;

  bool empty() const { return values.empty(); }
  std::size_t index(int x, int y, int z) const {
    return static_cast<std::size_t>(x) +
           static_cast<std::size_t>(dims.x()) *
               (static_cast<std::size_t>(y) + static_cast<std::size_t>(dims.y()) * static_cast<std::size_t>(z));
  }
  float at(int x, int y, int z) const { return values[index(x, y, z)]; }
  Eigen::Vector3d nodePosition(int x, int y, int z) const { return origin + voxel * Eigen::Vector3d(x, y, z); }
  Eigen::Vector3d boxMax() const { return origin + voxel * (dims.cast<double>() - Eigen::Vector3d::Ones()); }

  // Trilinear. Outside the grid: the value at the nearest point of the grid box plus the
  // distance to it, so the field keeps growing away from the object and stays continuous.
  template <typename T>
  T sample(const T p[3]) const;
  // Tricubic Catmull-Rom (C1 inside the grid), same outside rule; border cells repeat the edge.
  template <typename T>
  T sampleCubic(const T p[3]) const;

  double sample(const Eigen::Vector3d& p) const { return sample<double>(p.data()); }
  double sampleCubic(const Eigen::Vector3d& p) const { return sampleCubic<double>(p.data()); }
  // The analytic gradient of sample(): of the trilinear cell inside, plus the unit direction
  // away from the grid box outside.
  Eigen::Vector3d gradient(const Eigen::Vector3d& p) const;
  // sample() and gradient() from one cell lookup: the tracker's inner loop.
  double sampleWithGradient(const Eigen::Vector3d& p, Eigen::Vector3d& gradient) const;

 private:
  // Clamps p into the grid box; returns grid coordinates of the clamped point in g and the
  // distance from p to the box (zero inside).
  template <typename T>
  T clampToBox(const T p[3], T g[3]) const;
};

template <typename T>
T SdfGrid::clampToBox(const T p[3], T g[3]) const {
  using std::sqrt;
  const double inv = 1.0 / voxel;
  T outside2(0.0);
  bool outside = false;
  for (int a = 0; a < 3; ++a) {
    const double lo = origin[a], hi = origin[a] + voxel * (dims[a] - 1);
    const double s = scalarPart(p[a]);
    if (s < lo) {
      const T d = T(lo) - p[a];
      outside2 += d * d;
      outside = true;
      g[a] = T(0.0);
    } else if (s > hi) {
      const T d = p[a] - T(hi);
      outside2 += d * d;
      outside = true;
      g[a] = T(static_cast<double>(dims[a] - 1));
    } else {
      g[a] = (p[a] - T(lo)) * inv;
    }
  }
  // sqrt only when strictly outside: its derivative at zero is infinite.
  return outside ? T(sqrt(outside2)) : T(0.0);
}

template <typename T>
T SdfGrid::sample(const T p[3]) const {
  T g[3];
  const T out = clampToBox(p, g);
  int i[3];
  T t[3];
  for (int a = 0; a < 3; ++a) {
    i[a] = std::clamp(static_cast<int>(std::floor(scalarPart(g[a]))), 0, dims[a] - 2);
    t[a] = g[a] - T(static_cast<double>(i[a]));
  }
  auto v = [&](int dx, int dy, int dz) { return static_cast<double>(at(i[0] + dx, i[1] + dy, i[2] + dz)); };
  const T one(1.0);
  const T c00 = (one - t[0]) * v(0, 0, 0) + t[0] * v(1, 0, 0);
  const T c10 = (one - t[0]) * v(0, 1, 0) + t[0] * v(1, 1, 0);
  const T c01 = (one - t[0]) * v(0, 0, 1) + t[0] * v(1, 0, 1);
  const T c11 = (one - t[0]) * v(0, 1, 1) + t[0] * v(1, 1, 1);
  const T c0 = (one - t[1]) * c00 + t[1] * c10;
  const T c1 = (one - t[1]) * c01 + t[1] * c11;
  return (one - t[2]) * c0 + t[2] * c1 + out;
}

template <typename T>
T SdfGrid::sampleCubic(const T p[3]) const {
  T g[3];
  const T out = clampToBox(p, g);
  int i[3];
  T w[3][4];
  for (int a = 0; a < 3; ++a) {
    i[a] = std::clamp(static_cast<int>(std::floor(scalarPart(g[a]))), 0, dims[a] - 2);
    const T s = g[a] - T(static_cast<double>(i[a]));
    const T s2 = s * s, s3 = s2 * s;
    // Catmull-Rom weights of nodes i-1, i, i+1, i+2.
    w[a][0] = 0.5 * (-s3 + 2.0 * s2 - s);
    w[a][1] = 0.5 * (3.0 * s3 - 5.0 * s2 + 2.0);
    w[a][2] = 0.5 * (-3.0 * s3 + 4.0 * s2 + s);
    w[a][3] = 0.5 * (s3 - s2);
  }
  auto node = [&](int a, int k) { return std::clamp(i[a] - 1 + k, 0, dims[a] - 1); };
  T sum(0.0);
  for (int kz = 0; kz < 4; ++kz) {
    T plane(0.0);
    for (int ky = 0; ky < 4; ++ky) {
      T row(0.0);
      for (int kx = 0; kx < 4; ++kx)
        row += w[0][kx] * static_cast<double>(at(node(0, kx), node(1, ky), node(2, kz)));
      plane += w[1][ky] * row;
    }
    sum += w[2][kz] * plane;
  }
  return sum + out;
}

}  // namespace hocap::sdf
