#pragma once
// Meshes with known signed distances that the SDF tests share, all wound outward.
#include <Eigen/Geometry>
#include <cmath>

#include "io/mesh_io.h"

namespace hocap::test {

// A UV sphere with one vertex per pole, closed and outward.
inline io::TriangleMesh sdfSphere(const Eigen::Vector3f& c, float r, int rings, int segments) {
  io::TriangleMesh m;
  m.vertices.push_back(c + Eigen::Vector3f(0, 0, r));
  for (int i = 1; i < rings; ++i) {
    const double theta = M_PI * i / rings;
    for (int s = 0; s < segments; ++s) {
      const double phi = 2 * M_PI * s / segments;
      m.vertices.push_back(c + r * Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                                   std::cos(theta)).cast<float>());
    }
  }
  m.vertices.push_back(c - Eigen::Vector3f(0, 0, r));
  const int south = static_cast<int>(m.vertices.size()) - 1;
  auto ring = [&](int i, int s) { return 1 + (i - 1) * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) {
    m.faces.emplace_back(0, ring(1, s), ring(1, s + 1));
    for (int i = 1; i + 1 < rings; ++i) {
      m.faces.emplace_back(ring(i, s), ring(i + 1, s), ring(i + 1, s + 1));
      m.faces.emplace_back(ring(i, s), ring(i + 1, s + 1), ring(i, s + 1));
    }
    m.faces.emplace_back(ring(rings - 1, s), south, ring(rings - 1, s + 1));
  }
  return m;
}

// An axis-aligned cube of half side `h` around c, two triangles per face; `withTop` false
// leaves the +z face out (an open box).
inline io::TriangleMesh sdfCube(const Eigen::Vector3f& c, float h, bool withTop = true) {
  io::TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.push_back(c + h * Eigen::Vector3f(i & 1 ? 1.f : -1.f, i & 2 ? 1.f : -1.f, i & 4 ? 1.f : -1.f));
  // Quads counter-clockwise seen from outside.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (int q = 0; q < 6; ++q) {
    if (!withTop && q == 1) continue;
    m.faces.emplace_back(quads[q][0], quads[q][1], quads[q][2]);
    m.faces.emplace_back(quads[q][0], quads[q][2], quads[q][3]);
  }
  return m;
}

// A regular tetrahedron of circumradius r around c: its 70.5 degree edges are sharp enough
// that a plain face normal at a shared edge or vertex gives the wrong sign.
inline io::TriangleMesh sdfTetrahedron(const Eigen::Vector3f& c, float r) {
  const float k = r / std::sqrt(3.0f);
  io::TriangleMesh m;
  m.vertices = {c + k * Eigen::Vector3f(1, 1, 1), c + k * Eigen::Vector3f(1, -1, -1), c + k * Eigen::Vector3f(-1, 1, -1),
                c + k * Eigen::Vector3f(-1, -1, 1)};
  m.faces = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};
  return m;
}

// Six times the signed volume: positive for a closed mesh wound outward.
inline double signedVolume6(const io::TriangleMesh& m) {
  double v = 0;
  for (const auto& f : m.faces)
    v += m.vertices[f[0]].cast<double>().dot(m.vertices[f[1]].cast<double>().cross(m.vertices[f[2]].cast<double>()));
  return v;
}

// The exact signed distance of an axis-aligned box.
inline double boxDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& c, double h) {
  const Eigen::Vector3d q = (p - c).cwiseAbs() - Eigen::Vector3d::Constant(h);
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

}  // namespace hocap::test
