#pragma once
// The baseline a user would otherwise reach for: PCL's point-to-plane ICP of the scene points
// against the model surface. Used by `hocap bench` to measure SdfTracker against it on the
// same input.
#include <Eigen/Geometry>
#include <vector>

#include "io/mesh_io.h"

namespace hocap::objects {

struct IcpResult {
  Eigen::Isometry3d world_from_object = Eigen::Isometry3d::Identity();
  bool converged = false;
  double fitness = 0;  // PCL's mean squared correspondence distance
};

// `model` in the object frame with per-vertex normals; the ICP starts from worldFromObjectStart.
IcpResult pointToPlaneIcp(const std::vector<Eigen::Vector3f>& worldPoints, const io::TriangleMesh& model,
                          const Eigen::Isometry3d& worldFromObjectStart, int maxIterations = 50, double maxCorrespondence = 0.02);

}  // namespace hocap::objects
