// Ceres lives here and in few other files: its templates are heavy on a 2-core build machine.
#include "objects/sdf_tracker.h"
#include "objects/sdf_points_cost.h"

#include <ceres/ceres.h>

#include <cmath>
#include <memory>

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
    const double x = q[0], y = q[1], z = q[2], w = q[3];
    const Eigen::Quaterniond rotation(w, x, y, z);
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

// sqrt(w) (q - q_ref, t - t_ref), q_ref sign-aligned with q: the paper's smoothness term with
// the previous frame as reference, and the tie to the initial pose with that as reference.
struct SmoothnessResidual {
  SmoothnessResidual(const Eigen::Quaterniond& q, const Eigen::Vector3d& t, double w) : q_(q), t_(t), w_(std::sqrt(w)) {}
  template <typename T>
  bool operator()(const T* q, const T* t, T* r) const {
    for (int i = 0; i < 4; ++i) r[i] = T(w_) * (q[i] - T(q_.coeffs()[i]));
    for (int i = 0; i < 3; ++i) r[4 + i] = T(w_) * (t[i] - T(t_[i]));
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Quaterniond& q, const Eigen::Vector3d& t, double w) {
    return new ceres::AutoDiffCostFunction<SmoothnessResidual, 7, 4, 3>(new SmoothnessResidual(q, t, w));
  }
  Eigen::Quaterniond q_;
  Eigen::Vector3d t_;
  double w_;
};

double sdfAt(const sdf::SdfGrid& grid, const Eigen::Isometry3d& objectFromWorld, const Eigen::Vector3f& p) {
  const Eigen::Vector3d local = objectFromWorld * p.cast<double>();
  return grid.sample(local);
}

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

SdfTracker::SdfTracker(const sdf::SdfGrid& grid, TrackerParams params) : grid_(grid), params_(std::move(params)) {}

TrackResult SdfTracker::track(const std::vector<Eigen::Vector3f>& points, const Eigen::Isometry3d& init,
                              const std::optional<Eigen::Isometry3d>& previous, const std::optional<Eigen::Isometry3d>& prior) const {
  TrackResult result;
  result.world_from_object = init;
  if (points.empty()) {
    result.reason = "no points of the object in any view";
    return result;
  }
  Eigen::Quaterniond q(init.linear());
  Eigen::Vector3d t = init.translation();
  std::optional<Eigen::Quaterniond> qPrev;
  if (previous) {
    qPrev = Eigen::Quaterniond(previous->linear());
    if (qPrev->coeffs().dot(q.coeffs()) < 0) qPrev->coeffs() *= -1;  // the same rotation, nearer sign
  }
  std::optional<Eigen::Quaterniond> qPrior;
  if (prior) {
    qPrior = Eigen::Quaterniond(prior->linear());
    if (qPrior->coeffs().dot(q.coeffs()) < 0) qPrior->coeffs() *= -1;
  }
  std::vector<int> kept;
  for (std::size_t b = 0; b < params_.bands_m.size(); ++b) {
    const double band = params_.bands_m[b];
    // Coarse to fine in points as well: every earlier band only has to bring the pose into the
    // last band's reach, and a quarter of the points does that as well as all of them.
    const int stride = b + 1 < params_.bands_m.size() && points.size() > 4000 ? 4 : 1;
    Eigen::Isometry3d current = Eigen::Isometry3d::Identity();
    current.linear() = q.normalized().toRotationMatrix();
    current.translation() = t;
    const Eigen::Isometry3d objectFromWorld = current.inverse();
    kept.clear();
    for (int i = 0; i < static_cast<int>(points.size()); i += stride)
      if (std::abs(sdfAt(grid_, objectFromWorld, points[static_cast<std::size_t>(i)])) < band) kept.push_back(i);
    if (static_cast<int>(kept.size()) < params_.min_points) {
      result.reason = "only " + std::to_string(kept.size()) + " points within " + std::to_string(band) + " m of the surface";
      return result;
    }
    ceres::Problem::Options problemOptions;
    problemOptions.manifold_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(problemOptions);
    problem.AddParameterBlock(q.coeffs().data(), 4, new ceres::EigenQuaternionManifold);
    problem.AddParameterBlock(t.data(), 3);
    // Robust loss as iteratively reweighted least squares: Huber weights from this band's
    // starting residuals (a loss on one block of all points would act on their sum).
    std::vector<Eigen::Vector3d> bandPoints;
    std::vector<double> weights;
    for (int i : kept) {
      bandPoints.push_back(points[static_cast<std::size_t>(i)].cast<double>());
      const double r = std::abs(sdfAt(grid_, objectFromWorld, points[static_cast<std::size_t>(i)]));
      weights.push_back(params_.huber_m > 0 && r > params_.huber_m ? params_.huber_m / r : 1.0);
    }
    problem.AddResidualBlock(new SdfPointsCost(bandPoints, weights, &grid_), nullptr, q.coeffs().data(), t.data());
    if (qPrev && params_.smoothness > 0)
      problem.AddResidualBlock(SmoothnessResidual::Create(*qPrev, previous->translation(), params_.smoothness * static_cast<double>(kept.size())), nullptr,
                               q.coeffs().data(), t.data());
    if (qPrior && params_.prior_weight > 0)
      problem.AddResidualBlock(SmoothnessResidual::Create(*qPrior, prior->translation(), params_.prior_weight * static_cast<double>(kept.size())), nullptr,
                               q.coeffs().data(), t.data());
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;  // 7 unknowns: J^T J is tiny
    options.max_num_iterations = params_.iterations_per_band;
    // Earlier bands stop when a step improves the cost by under 0.1% (they only bring the pose
    // into reach); the last band converges fully.
    options.function_tolerance = b + 1 < params_.bands_m.size() ? 1e-3 : 1e-5;
    options.num_threads = 1;  // frames are the unit of parallel work, not residuals
    options.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    result.iterations += static_cast<int>(summary.iterations.size());
  }
  result.world_from_object = Eigen::Isometry3d::Identity();
  result.world_from_object.linear() = q.normalized().toRotationMatrix();
  result.world_from_object.translation() = t;
  const Eigen::Isometry3d objectFromWorld = result.world_from_object.inverse();
  double sum = 0;
  for (int i : kept) sum += std::pow(sdfAt(grid_, objectFromWorld, points[static_cast<std::size_t>(i)]), 2);
  result.points = static_cast<int>(kept.size());
  result.rms_sdf_m = std::sqrt(sum / std::max(1, result.points));
  result.inlier_fraction = static_cast<double>(kept.size()) / static_cast<double>(points.size());
  result.ok = true;
  return result;
}

}  // namespace hocap::objects
