// Ceres lives here and in few other files: its templates are heavy on a 2-core build machine.
#include "objects/sdf_points_cost.h"

#include <ceres/ceres.h>

#include <cmath>

namespace hocap::objects {
namespace {

// r_i = sqrt(w_i) SDF(object_from_world * p_i) for every point in one block, with
// world_from_object = (q, t), q stored x, y, z, w (Eigen). One block rather than one per point:
// Ceres' per-block bookkeeping would cost more than the residuals. Derivatives come from
// the grid's analytic trilinear gradient and the chain rule through the rotation.
class SdfPointsCost : public ceres::CostFunction {
 public:
  SdfPointsCost(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& weights, const sdf::SdfGrid* grid)
      : points_(points), sqrtWeights_(weights.size()), grid_(grid) {
    for (std::size_t i = 0; i < weights.size(); ++i) sqrtWeights_[i] = std::sqrt(weights[i]);
    set_num_residuals(static_cast<int>(points.size()));
    mutable_parameter_block_sizes()->push_back(4);
    mutable_parameter_block_sizes()->push_back(3);
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* q = parameters[0];
    const double* t = parameters[1];
    if (!jacobians || (!jacobians[0] && !jacobians[1])) {
      const Eigen::Quaterniond rotation(q[3], q[0], q[1], q[2]);
      const Eigen::Matrix3d objectFromWorld = rotation.conjugate().toRotationMatrix();
      const Eigen::Vector3d tt(t[0], t[1], t[2]);
      for (std::size_t i = 0; i < points_.size(); ++i) {
        const Eigen::Vector3d local = objectFromWorld * (points_[i] - tt);
        residuals[i] = sqrtWeights_[i] * grid_->sample<double>(local.data());
      }
      return true;
    }
    // Analytic derivatives: r = SDF(R^T (p - t)) with R = R(q) as Eigen builds it from
    // x, y, z, w; dr/dt = -(R g)^T and dr/dq_k = (p - t)^T (dR/dq_k) g, g the grid's gradient.
    const Eigen::Quaterniond rotation(q[3], q[0], q[1], q[2]);
    const Eigen::Matrix3d R = rotation.toRotationMatrix();
    Eigen::Matrix3d dR[4];
    rotationDerivatives(q, dR);
    const Eigen::Vector3d tt(t[0], t[1], t[2]);
    const Eigen::Matrix3d Rt = R.transpose();
    for (std::size_t i = 0; i < points_.size(); ++i) {
      const Eigen::Vector3d v = points_[i] - tt;
      const Eigen::Vector3d local = Rt * v;
      const double sw = sqrtWeights_[i];
      Eigen::Vector3d g;
      residuals[i] = sw * grid_->sampleWithGradient(local, g);
      if (jacobians[0])
        for (int k = 0; k < 4; ++k) jacobians[0][i * 4 + k] = sw * v.dot(dR[k] * g);
      if (jacobians[1]) {
        const Eigen::Vector3d dt = -sw * (R * g);
        for (int k = 0; k < 3; ++k) jacobians[1][i * 3 + k] = dt[k];
      }
    }
    return true;
  }

 private:
  const std::vector<Eigen::Vector3d>& points_;
  std::vector<double> sqrtWeights_;
  const sdf::SdfGrid* grid_;
};

}  // namespace

void rotationDerivatives(const double* q, Eigen::Matrix3d dR[4]) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  dR[0] << 0, 2 * y, 2 * z, 2 * y, -4 * x, -2 * w, 2 * z, 2 * w, -4 * x;
  dR[1] << -4 * y, 2 * x, 2 * w, 2 * x, 0, 2 * z, -2 * w, 2 * z, -4 * y;
  dR[2] << -4 * z, -2 * w, 2 * x, 2 * w, -4 * z, 2 * y, 2 * x, 2 * y, 0;
  dR[3] << 0, -2 * z, 2 * y, 2 * z, 0, -2 * x, -2 * y, 2 * x, 0;
}

ceres::CostFunction* makeSdfPointsCost(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& weights, const sdf::SdfGrid* grid) {
  return new SdfPointsCost(points, weights, grid);
}

}  // namespace hocap::objects
