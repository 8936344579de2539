#pragma once
// Exact signed distance from a point to a triangle mesh: the closest triangle through an AABB
// tree, the sign from the angle-weighted pseudo-normal of the closest feature (face, edge or
// vertex), which is correct for closed meshes (Baerentzen and Aanaes 2005) and degrades only
// near the holes of open ones.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "io/mesh_io.h"

namespace hocap::sdf {

class MeshDistance {
 public:
  // Throws io::FormatError when the mesh has no vertices, no non-degenerate faces, or a face
  // index out of range. Degenerate (zero-area) faces are left out.
  explicit MeshDistance(const io::TriangleMesh& mesh);

  struct Result {
    double distance = 0;     // signed, negative inside
    Eigen::Vector3d closest = Eigen::Vector3d::Zero();
    int triangle = -1;       // internal index, a good `hint` for a nearby query
  };
  // `hint` is a triangle tried first (e.g. the previous query's): it only speeds the search up
  // by tightening the bound early; the distance found is the same.
  Result query(const Eigen::Vector3d& p, int hint = -1) const;

  const Eigen::Vector3d& boxMin() const { return boxMin_; }
  const Eigen::Vector3d& boxMax() const { return boxMax_; }
  int triangleCount() const { return static_cast<int>(tris_.size()); }
  // The share of edges (corners welded by position) that border only one face: 0 for a
  // closed mesh; a scanned model cut open at its base has a good part of its edges there.
  double openEdgeFraction() const { return openEdgeFraction_; }

 private:
  struct Triangle {
    Eigen::Vector3d a, b, c;
    Eigen::Vector3d faceNormal;
    std::array<int, 3> vertex;  // pseudo-normal ids of a, b, c
    std::array<int, 3> edge;    // pseudo-normal ids of ab, bc, ca
  };
  struct Node {
    Eigen::Vector3d lo, hi;
    int first = 0;   // leaf: first triangle; inner: index of the second child (first is next)
    int count = 0;   // leaf: triangle count; 0 marks an inner node
  };

  int build(int begin, int end, std::vector<Eigen::Vector3d>& centroids, std::vector<int>& order);
  static double boxDistance2(const Node& n, const Eigen::Vector3d& p);

  std::vector<Triangle> tris_;
  std::vector<Node> nodes_;
  std::vector<Eigen::Vector3d> vertexNormals_;
  std::vector<Eigen::Vector3d> edgeNormals_;
  Eigen::Vector3d boxMin_, boxMax_;
  double openEdgeFraction_ = 0;
};

}  // namespace hocap::sdf
