#include "sdf/mesh_distance.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <unordered_map>

#include "io/format_error.h"

namespace hocap::sdf {
namespace {

constexpr int kLeafSize = 4;
const char* const kSource = "(mesh for SDF)";

enum class Feature { Face, VertexA, VertexB, VertexC, EdgeAB, EdgeBC, EdgeCA };

struct Closest {
  Eigen::Vector3d point;
  Feature feature;
};

// The closest point of triangle abc to p by Voronoi regions of its vertices, edges and face
// (Ericson, Real-Time Collision Detection, 5.1.5), with the region it lies in.
Closest closestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {a, Feature::VertexA};
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {b, Feature::VertexB};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return {a + (d1 / (d1 - d3)) * ab, Feature::EdgeAB};
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {c, Feature::VertexC};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return {a + (d2 / (d2 - d6)) * ac, Feature::EdgeCA};
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0)
    return {b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b), Feature::EdgeBC};
  const double denom = 1.0 / (va + vb + vc);
  return {a + ab * (vb * denom) + ac * (vc * denom), Feature::Face};
}

double angleAt(const Eigen::Vector3d& at, const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
  const Eigen::Vector3d e1 = u - at, e2 = v - at;
  return std::atan2(e1.cross(e2).norm(), e1.dot(e2));
}

}  // namespace

MeshDistance::MeshDistance(const io::TriangleMesh& mesh) {
  if (mesh.vertices.empty()) throw io::FormatError(kSource, "mesh has no vertices");
  if (mesh.faces.empty()) throw io::FormatError(kSource, "mesh has no faces");
  const int nv = static_cast<int>(mesh.vertices.size());
  // Corners at the same position are one vertex for the pseudo-normals: assimp's OBJ reader
  // gives every face its own corners, which would otherwise leave each edge with one face.
  std::vector<int> weld(mesh.vertices.size());
  {
    std::unordered_map<std::uint64_t, std::vector<int>> byPosition;
    for (int i = 0; i < nv; ++i) {
      const auto& v = mesh.vertices[static_cast<std::size_t>(i)];
      std::uint32_t bits[3];
      std::memcpy(bits, v.data(), sizeof bits);
      const std::uint64_t key = (std::uint64_t{bits[0]} * 0x9E3779B97F4A7C15ull) ^
                                (std::uint64_t{bits[1]} * 0xC2B2AE3D27D4EB4Full) ^ bits[2];
      auto& same = byPosition[key];
      int id = i;
      for (int j : same)
        if (mesh.vertices[static_cast<std::size_t>(j)] == v) id = j;
      if (id == i) same.push_back(i);
      weld[static_cast<std::size_t>(i)] = id;
    }
  }
  vertexNormals_.assign(mesh.vertices.size(), Eigen::Vector3d::Zero());
  std::unordered_map<std::uint64_t, int> edgeIds;
  auto edgeId = [&](int u, int v) {
    const auto key = (static_cast<std::uint64_t>(std::min(u, v)) << 32) | static_cast<std::uint32_t>(std::max(u, v));
    const auto [it, added] = edgeIds.try_emplace(key, static_cast<int>(edgeNormals_.size()));
    if (added) edgeNormals_.push_back(Eigen::Vector3d::Zero());
    return it->second;
  };

  std::vector<Triangle> input;
  input.reserve(mesh.faces.size());
  for (const auto& f : mesh.faces) {
    for (int k = 0; k < 3; ++k)
      if (f[k] < 0 || f[k] >= nv) throw io::FormatError(kSource, "face index " + std::to_string(f[k]) + " out of range");
    const std::array<int, 3> w = {weld[static_cast<std::size_t>(f[0])], weld[static_cast<std::size_t>(f[1])],
                                  weld[static_cast<std::size_t>(f[2])]};
    Triangle t;
    t.a = mesh.vertices[static_cast<std::size_t>(f[0])].cast<double>();
    t.b = mesh.vertices[static_cast<std::size_t>(f[1])].cast<double>();
    t.c = mesh.vertices[static_cast<std::size_t>(f[2])].cast<double>();
    const Eigen::Vector3d n = (t.b - t.a).cross(t.c - t.a);
    // Zero-area faces have no normal; their points lie on their neighbours' edges anyway.
    const double scale = (t.b - t.a).squaredNorm() + (t.c - t.a).squaredNorm();
    if (!(n.norm() > 1e-12 * scale)) continue;
    t.faceNormal = n.normalized();
    t.vertex = w;
    t.edge = {edgeId(w[0], w[1]), edgeId(w[1], w[2]), edgeId(w[2], w[0])};
    // Angle-weighted vertex normals; edges weigh both faces equally (the angle is pi each).
    vertexNormals_[static_cast<std::size_t>(w[0])] += angleAt(t.a, t.b, t.c) * t.faceNormal;
    vertexNormals_[static_cast<std::size_t>(w[1])] += angleAt(t.b, t.c, t.a) * t.faceNormal;
    vertexNormals_[static_cast<std::size_t>(w[2])] += angleAt(t.c, t.a, t.b) * t.faceNormal;
    for (int e : t.edge) edgeNormals_[static_cast<std::size_t>(e)] += t.faceNormal;
    input.push_back(t);
  }
  if (input.empty()) throw io::FormatError(kSource, "mesh has only degenerate faces");
  {
    std::vector<int> uses(edgeNormals_.size(), 0);
    for (const auto& t : input)
      for (int e : t.edge) ++uses[static_cast<std::size_t>(e)];
    const auto open = std::count(uses.begin(), uses.end(), 1);
    openEdgeFraction_ = static_cast<double>(open) / static_cast<double>(std::max<std::size_t>(1, uses.size()));
  }

  std::vector<Eigen::Vector3d> centroids;
  std::vector<int> order(input.size());
  centroids.reserve(input.size());
  for (std::size_t i = 0; i < input.size(); ++i) {
    centroids.push_back((input[i].a + input[i].b + input[i].c) / 3.0);
    order[i] = static_cast<int>(i);
  }
  tris_.reserve(input.size());
  for (std::size_t i = 0; i < input.size(); ++i) tris_.push_back(input[i]);  // filled by build()
  nodes_.reserve(2 * input.size() / kLeafSize + 2);
  build(0, static_cast<int>(input.size()), centroids, order);
  for (std::size_t i = 0; i < order.size(); ++i) tris_[i] = input[static_cast<std::size_t>(order[i])];
  boxMin_ = nodes_.front().lo;
  boxMax_ = nodes_.front().hi;
}

int MeshDistance::build(int begin, int end, std::vector<Eigen::Vector3d>& centroids, std::vector<int>& order) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  Eigen::Vector3d clo = lo, chi = hi;
  for (int i = begin; i < end; ++i) {
    const auto& t = tris_[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])];
    lo = lo.cwiseMin(t.a).cwiseMin(t.b).cwiseMin(t.c);
    hi = hi.cwiseMax(t.a).cwiseMax(t.b).cwiseMax(t.c);
    const auto& c = centroids[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])];
    clo = clo.cwiseMin(c);
    chi = chi.cwiseMax(c);
  }
  nodes_[static_cast<std::size_t>(id)].lo = lo;
  nodes_[static_cast<std::size_t>(id)].hi = hi;
  if (end - begin <= kLeafSize) {
    nodes_[static_cast<std::size_t>(id)].first = begin;
    nodes_[static_cast<std::size_t>(id)].count = end - begin;
    return id;
  }
  // Median split along the longest extent of the centroids.
  int axis = 0;
  (chi - clo).maxCoeff(&axis);
  const int mid = begin + (end - begin) / 2;
  std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end, [&](int u, int v) {
    const double cu = centroids[static_cast<std::size_t>(u)][axis], cv = centroids[static_cast<std::size_t>(v)][axis];
    return cu < cv || (cu == cv && u < v);  // ties by index: the same tree on every run
  });
  build(begin, mid, centroids, order);
  const int second = build(mid, end, centroids, order);
  nodes_[static_cast<std::size_t>(id)].first = second;
  return id;
}

double MeshDistance::boxDistance2(const Node& n, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = (n.lo - p).cwiseMax(p - n.hi).cwiseMax(0.0);
  return d.squaredNorm();
}

MeshDistance::Result MeshDistance::query(const Eigen::Vector3d& p, int hint) const {
  double best2 = std::numeric_limits<double>::infinity();
  int bestTri = -1;
  Closest best{p, Feature::Face};
  auto test = [&](int i) {
    const auto& t = tris_[static_cast<std::size_t>(i)];
    const Closest c = closestOnTriangle(p, t.a, t.b, t.c);
    const double d2 = (p - c.point).squaredNorm();
    if (d2 < best2 || (d2 == best2 && i < bestTri)) {
      best2 = d2;
      bestTri = i;
      best = c;
    }
  };
  if (hint >= 0 && hint < triangleCount()) test(hint);

  // Depth-first, nearer child first, pruning boxes no nearer than the best so far.
  int stack[64];
  double stackD2[64];
  int top = 0;
  stack[top] = 0;
  stackD2[top++] = boxDistance2(nodes_[0], p);
  while (top > 0) {
    --top;
    if (stackD2[top] > best2) continue;
    const Node& n = nodes_[static_cast<std::size_t>(stack[top])];
    if (n.count > 0) {
      for (int i = n.first; i < n.first + n.count; ++i) test(i);
      continue;
    }
    const int l = stack[top] + 1, r = n.first;
    const double dl = boxDistance2(nodes_[static_cast<std::size_t>(l)], p);
    const double dr = boxDistance2(nodes_[static_cast<std::size_t>(r)], p);
    const bool leftFirst = dl <= dr;
    if ((leftFirst ? dr : dl) <= best2) {
      stack[top] = leftFirst ? r : l;
      stackD2[top++] = leftFirst ? dr : dl;
    }
    if ((leftFirst ? dl : dr) <= best2) {
      stack[top] = leftFirst ? l : r;
      stackD2[top++] = leftFirst ? dl : dr;
    }
  }

  const auto& t = tris_[static_cast<std::size_t>(bestTri)];
  const Eigen::Vector3d* normal = &t.faceNormal;
  switch (best.feature) {
    case Feature::Face: break;
    case Feature::VertexA: normal = &vertexNormals_[static_cast<std::size_t>(t.vertex[0])]; break;
    case Feature::VertexB: normal = &vertexNormals_[static_cast<std::size_t>(t.vertex[1])]; break;
    case Feature::VertexC: normal = &vertexNormals_[static_cast<std::size_t>(t.vertex[2])]; break;
    case Feature::EdgeAB: normal = &edgeNormals_[static_cast<std::size_t>(t.edge[0])]; break;
    case Feature::EdgeBC: normal = &edgeNormals_[static_cast<std::size_t>(t.edge[1])]; break;
    case Feature::EdgeCA: normal = &edgeNormals_[static_cast<std::size_t>(t.edge[2])]; break;
  }
  const double dist = std::sqrt(best2);
  Result r;
  r.closest = best.point;
  r.triangle = bestTri;
  r.distance = (p - best.point).dot(*normal) < 0 ? -dist : dist;
  return r;
}

}  // namespace hocap::sdf
