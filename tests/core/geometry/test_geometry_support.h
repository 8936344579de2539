#pragma once
// Meshes and cameras the geometry tests share.
#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "geometry/pinhole_camera.h"
#include "geometry/se3.h"

namespace hocap::test {

inline geometry::PinholeCamera d455Camera(const Eigen::Isometry3d& worldFromCam = Eigen::Isometry3d::Identity()) {
  geometry::PinholeCamera c;
  c.K << 607.5, 0, 321.3, 0, 606.9, 242.1, 0, 0, 1;
  c.width = 640;
  c.height = 480;
  c.world_from_cam = worldFromCam;
  return c;
}

struct TestMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> faces;
};

// A UV sphere of `radius` at the origin; fine enough that its chords stay within microns.
inline TestMesh uvSphere(float radius, int rings, int segments) {
  TestMesh m;
  for (int r = 0; r <= rings; ++r) {
    const double theta = M_PI * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double phi = 2 * M_PI * s / segments;
      m.vertices.emplace_back(static_cast<float>(radius * std::sin(theta) * std::cos(phi)),
                              static_cast<float>(radius * std::sin(theta) * std::sin(phi)),
                              static_cast<float>(radius * std::cos(theta)));
    }
  }
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const int a = r * segments + s, b = r * segments + (s + 1) % segments;
      const int c = a + segments, d = b + segments;
      m.faces.emplace_back(a, c, b);
      m.faces.emplace_back(b, c, d);
    }
  return m;
}

// A square of side `size` in the object's z = 0 plane.
inline TestMesh square(float size) {
  const float h = size / 2;
  return {{{-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0}}, {{0, 1, 2}, {0, 2, 3}}};
}

}  // namespace hocap::test
