#include "synth/mesh_tools.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <tuple>

namespace hocap::synth {

void computeNormals(io::TriangleMesh& mesh) {
  mesh.normals.assign(mesh.vertices.size(), Eigen::Vector3f::Zero());
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3f& a = mesh.vertices[static_cast<std::size_t>(f[0])];
    const Eigen::Vector3f n = (mesh.vertices[static_cast<std::size_t>(f[1])] - a).cross(mesh.vertices[static_cast<std::size_t>(f[2])] - a);
    for (int k = 0; k < 3; ++k) mesh.normals[static_cast<std::size_t>(f[k])] += n;  // |n| = 2 area: area weighting
  }
  for (auto& n : mesh.normals) n = n.norm() > 0 ? n.normalized() : Eigen::Vector3f::UnitZ();
}

void sphericalUvs(io::TriangleMesh& mesh) {
  const Eigen::Vector3f c = bounds(mesh).center().cast<float>();
  mesh.uvs.clear();
  for (const auto& v : mesh.vertices) {
    const Eigen::Vector3f d = (v - c).normalized();
    mesh.uvs.emplace_back(0.5f + std::atan2(d.y(), d.x()) / (2 * static_cast<float>(M_PI)), 0.5f + std::asin(std::clamp(d.z(), -1.f, 1.f)) / static_cast<float>(M_PI));
  }
}

Eigen::AlignedBox3d bounds(const io::TriangleMesh& mesh) {
  Eigen::AlignedBox3d b;
  for (const auto& v : mesh.vertices) b.extend(v.cast<double>());
  return b;
}

void transform(io::TriangleMesh& mesh, const Eigen::Affine3d& t) {
  for (auto& v : mesh.vertices) v = (t * v.cast<double>()).cast<float>();
  const Eigen::Matrix3d r = t.linear();
  for (auto& n : mesh.normals) n = (r * n.cast<double>()).normalized().cast<float>();
}

io::TriangleMesh simplify(const io::TriangleMesh& mesh, std::size_t maxVertices) {
  if (mesh.vertices.size() <= maxVertices) return mesh;
  const double extent = bounds(mesh).diagonal().maxCoeff();
  // Grow the cell until few enough clusters remain; each cluster becomes its mean vertex.
  for (double cell = extent / 200; cell < extent; cell *= 1.15) {
    std::map<std::tuple<long, long, long>, int> clusterOf;
    std::vector<int> remap(mesh.vertices.size());
    std::vector<Eigen::Vector3d> sum;
    std::vector<int> count;
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      const auto& v = mesh.vertices[i];
      const auto key = std::make_tuple(std::lround(std::floor(v.x() / cell)), std::lround(std::floor(v.y() / cell)), std::lround(std::floor(v.z() / cell)));
      auto [it, inserted] = clusterOf.emplace(key, static_cast<int>(sum.size()));
      if (inserted) {
        sum.emplace_back(Eigen::Vector3d::Zero());
        count.push_back(0);
      }
      remap[i] = it->second;
      sum[static_cast<std::size_t>(it->second)] += v.cast<double>();
      ++count[static_cast<std::size_t>(it->second)];
    }
    if (sum.size() > maxVertices) continue;
    io::TriangleMesh out;
    for (std::size_t c = 0; c < sum.size(); ++c) out.vertices.push_back((sum[c] / count[c]).cast<float>());
    for (const auto& f : mesh.faces) {
      const Eigen::Vector3i g(remap[static_cast<std::size_t>(f[0])], remap[static_cast<std::size_t>(f[1])], remap[static_cast<std::size_t>(f[2])]);
      if (g[0] != g[1] && g[1] != g[2] && g[0] != g[2]) out.faces.push_back(g);
    }
    computeNormals(out);
    return out;
  }
  return mesh;
}

io::TriangleMesh makeBox(const Eigen::Vector3d& size, int n) {
  io::TriangleMesh m;
  const Eigen::Vector3d h = size / 2;
  // Six faces, each a grid in its own (u, v) plane with an outward normal.
  const std::array<std::array<Eigen::Vector3d, 3>, 6> frames{{
      {{Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()}},
      {{Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitZ()}},
      {{Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX()}},
      {{Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitX()}},
      {{Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()}},
      {{Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitY()}},
  }};
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const auto& [u, v, w] = frames[f];
    const int base = static_cast<int>(m.vertices.size());
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        const double a = 2.0 * i / n - 1, b = 2.0 * j / n - 1;
        const Eigen::Vector3d p = (a * u + b * v + w).cwiseProduct(h);
        m.vertices.push_back(p.cast<float>());
        m.normals.push_back(w.cast<float>());
        m.uvs.emplace_back(static_cast<float>((static_cast<double>(f % 3) + i / double(n)) / 3.0), static_cast<float>((static_cast<double>(f / 3) + j / double(n)) / 2.0));
      }
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const int a = base + j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
        m.faces.emplace_back(a, b, d);
        m.faces.emplace_back(a, d, c);
      }
  }
  return m;
}

io::TriangleMesh makeCylinder(double radius, double height, int segments, int rings) {
  io::TriangleMesh m;
  for (int r = 0; r <= rings; ++r)
    for (int s = 0; s <= segments; ++s) {
      const double phi = 2 * M_PI * s / segments;
      const double z = height * (static_cast<double>(r) / rings - 0.5);
      m.vertices.emplace_back(static_cast<float>(radius * std::cos(phi)), static_cast<float>(radius * std::sin(phi)), static_cast<float>(z));
      m.normals.emplace_back(static_cast<float>(std::cos(phi)), static_cast<float>(std::sin(phi)), 0.f);
      m.uvs.emplace_back(static_cast<float>(s) / static_cast<float>(segments), static_cast<float>(r) / static_cast<float>(rings) * 0.75f);
    }
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const int a = r * (segments + 1) + s, b = a + 1, c = a + segments + 1, d = c + 1;
      m.faces.emplace_back(a, b, d);
      m.faces.emplace_back(a, d, c);
    }
  for (const double side : {-1.0, 1.0}) {  // caps: a centre vertex and a fan
    const int centre = static_cast<int>(m.vertices.size());
    m.vertices.emplace_back(0.f, 0.f, static_cast<float>(side * height / 2));
    m.normals.emplace_back(0.f, 0.f, static_cast<float>(side));
    m.uvs.emplace_back(0.5f, 0.875f);
    const int first = static_cast<int>(m.vertices.size());
    for (int s = 0; s <= segments; ++s) {
      const double phi = 2 * M_PI * s / segments;
      m.vertices.emplace_back(static_cast<float>(radius * std::cos(phi)), static_cast<float>(radius * std::sin(phi)), static_cast<float>(side * height / 2));
      m.normals.emplace_back(0.f, 0.f, static_cast<float>(side));
      m.uvs.emplace_back(static_cast<float>(0.5 + 0.1 * std::cos(phi)), static_cast<float>(0.875 + 0.1 * std::sin(phi)));
    }
    for (int s = 0; s < segments; ++s) {
      if (side > 0) m.faces.emplace_back(centre, first + s, first + s + 1);
      else m.faces.emplace_back(centre, first + s + 1, first + s);
    }
  }
  return m;
}

}  // namespace hocap::synth
