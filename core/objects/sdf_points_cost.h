#pragma once
// The object SDF term of the paper's eq. 3 as one Ceres cost over a pose block (q as x, y, z, w
// with Eigen's quaternion manifold; t in metres): r_i = sqrt(w_i) SDF(object_from_world * p_i),
// analytic derivatives. The joint refinement solves with it (SdfTracker has its own 6x6 solver).
#include <Eigen/Core>
#include <vector>

#include "sdf/sdf_grid.h"

namespace ceres {
class CostFunction;
}

namespace hocap::objects {

// dR/dq_k of the rotation matrix Eigen builds from a unit quaternion q = (x, y, z, w): the chain
// rule of every cost whose points go through R(q)^T.
void rotationDerivatives(const double* q, Eigen::Matrix3d dR[4]);

// `points` (world) and `grid` are referenced, not copied: they must outlive the cost.
ceres::CostFunction* makeSdfPointsCost(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& weights, const sdf::SdfGrid* grid);

}  // namespace hocap::objects
