// Ceres lives here and in few other files: its templates are heavy on a 2-core build machine.
#include "hands/mano_fitter.h"
#include "geometry/se3.h"

#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <numeric>


namespace hocap::hands {
namespace {

using Targets = std::array<Eigen::Vector3d, 21>;
using Weights = std::array<double, 21>;

struct JointTerm {
  int joint;
  Eigen::Vector3d target;
  double scale;  // 1000 sqrt(w_j / sum w): the mean of eq. 7 in mm^2
};
struct PixelTerm {
  Eigen::Matrix<double, 3, 4> P;  // K [R | t] of cam_from_world
  int joint;
  Eigen::Vector2d pixel;
  double scale;
};

// Eq. 7's keypoint terms in one block: 1000 sqrt(w_j) (J_j(pose) - target_j) for the 3D
// keypoints and sqrt(w_o) (pi(P J_j) - pixel_o) for the 2D ones, from one joints-only forward
// with analytic derivatives (hands/mano_surface.h's posedJoints).
class KeypointCost : public ceres::CostFunction {
 public:
  KeypointCost(const ManoSurfaceModel& surface, const ShapedMano& shaped, std::vector<JointTerm> terms, std::vector<PixelTerm> pixels)
      : surface_(surface), shaped_(shaped), terms_(std::move(terms)), pixels_(std::move(pixels)) {
    set_num_residuals(static_cast<int>(3 * terms_.size() + 2 * pixels_.size()));
    mutable_parameter_block_sizes()->push_back(kManoPoseSize);
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const bool wantJacobian = jacobians && jacobians[0];
    RowMatrixX3<double> joints;
    PoseJacobian dJ;
    posedJoints(surface_, shaped_, parameters[0], joints, wantJacobian ? &dJ : nullptr);
    using Row = Eigen::Map<Eigen::Matrix<double, 1, kManoPoseSize>>;
    int r = 0;
    for (const JointTerm& t : terms_)
      for (int a = 0; a < 3; ++a, ++r) {
        residuals[r] = t.scale * (joints(t.joint, a) - t.target[a]);
        if (wantJacobian) Row(jacobians[0] + r * kManoPoseSize) = t.scale * dJ.row(3 * t.joint + a);
      }
    for (const PixelTerm& o : pixels_) {
      const Eigen::Vector3d X = joints.row(o.joint).transpose();
      const Eigen::Vector3d x = o.P.leftCols<3>() * X + o.P.col(3);
      const bool behind = x[2] < 1e-4;  // no information, not a huge error
      for (int a = 0; a < 2; ++a, ++r) {
        residuals[r] = behind ? 0.0 : o.scale * (x[a] / x[2] - o.pixel[a]);
        if (!wantJacobian) continue;
        Row row(jacobians[0] + r * kManoPoseSize);
        if (behind) {
          row.setZero();
          continue;
        }
        // d(x_a / x_2)/dX = (P_a - (x_a / x_2) P_2) / x_2, then through the joint's Jacobian.
        const Eigen::RowVector3d dpx = (o.P.row(a).head<3>() - x[a] / x[2] * o.P.row(2).head<3>()) / x[2];
        row = o.scale * dpx * dJ.middleRows<3>(3 * o.joint);
      }
    }
    return true;
  }

 private:
  const ManoSurfaceModel& surface_;
  const ShapedMano& shaped_;
  std::vector<JointTerm> terms_;
  std::vector<PixelTerm> pixels_;
};

// Eq. 4: lambda2 ||theta_pca||^2, the PCA coefficients pulled towards MANO's mean hand.
struct PosePrior {
  double scale;
  template <typename T>
  bool operator()(const T* pose, T* r) const {
    for (int c = 0; c < kManoPcaComponents; ++c) r[c] = scale * pose[3 + c];
    return true;
  }
};

// sqrt(w) (pose - previous), translation in mm: the temporal tie of a sequence's fit.
struct Smoothness {
  Pose51 previous;
  double scale;
  template <typename T>
  bool operator()(const T* pose, T* r) const {
    for (int i = 0; i < kManoPoseSize; ++i) r[i] = (i >= 48 ? 1000 * scale : scale) * (pose[i] - previous[i]);
    return true;
  }
};

// Everything both passes check before solving: a NaN must give a reason, never a crash.
std::string checkInputs(const Targets& targets, const Weights& weights, const Pose51& start, const std::array<double, 10>& betas,
                        const std::optional<Pose51>& previous, const std::vector<JointObservation2D>& observations, int minJoints) {
  int valid = 0;
  for (int j = 0; j < 21; ++j) {
    const double w = weights[static_cast<std::size_t>(j)];
    if (!std::isfinite(w) || w < 0) return "weight of joint " + std::to_string(j) + " is " + std::to_string(w);
    if (w == 0) continue;
    if (!targets[static_cast<std::size_t>(j)].allFinite()) return "target of joint " + std::to_string(j) + " is not finite";
    ++valid;
  }
  if (valid < minJoints)
    return "only " + std::to_string(valid) + " joints with a target (at least " + std::to_string(minJoints) + " needed)";
  if (!start.allFinite()) return "start pose is not finite";
  for (double b : betas)
    if (!std::isfinite(b)) return "betas are not finite";
  if (previous && !previous->allFinite()) return "previous pose is not finite";
  for (const auto& o : observations)
    if (o.joint < 0 || o.joint >= 21 || !o.pixel.allFinite() || !std::isfinite(o.weight) || o.weight < 0)
      return "a 2D observation has a bad joint, pixel or weight";
  return {};
}

// The model with the betas of one fit: the constants of eq. 7's forward pass.
struct Shaped {
  const ManoSurfaceModel& surface;
  ShapedMano mano;
};

std::array<Eigen::Vector3d, 21> jointsAt(const Shaped& jm, const Pose51& pose) {
  RowMatrixX3<double> j;
  posedJoints(jm.surface, jm.mano, pose.data(), j, nullptr);
  std::array<Eigen::Vector3d, 21> out;
  for (int i = 0; i < 21; ++i) out[static_cast<std::size_t>(i)] = j.row(i).transpose();
  return out;
}

double meanJointError(const Shaped& jm, const Pose51& pose, const Targets& targets, const Weights& weights) {
  const auto joints = jointsAt(jm, pose);
  double sum = 0;
  int n = 0;
  for (std::size_t j = 0; j < 21; ++j)
    if (weights[j] > 0) sum += (joints[j] - targets[j]).norm(), ++n;
  return n ? sum / n : 0;
}

// Moves the start rigidly (about the wrist) onto the targets by a weighted Kabsch fit of the
// palm joints (wrist, the five finger bases), or of all joints given if fewer than 3 of those.
// The global rotation and translation of pose51 absorb any rigid motion exactly.
Pose51 rigidStart(const Shaped& jm, const Pose51& start, const Targets& targets, const Weights& weights) {
  const auto joints = jointsAt(jm, start);
  std::vector<int> use;
  for (int j : {0, 1, 5, 9, 13, 17})
    if (weights[static_cast<std::size_t>(j)] > 0) use.push_back(j);
  if (use.size() < 3) {
    use.clear();
    for (int j = 0; j < 21; ++j)
      if (weights[static_cast<std::size_t>(j)] > 0) use.push_back(j);
  }
  double wsum = 0;
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  for (int j : use) {
    const double w = weights[static_cast<std::size_t>(j)];
    wsum += w;
    ca += w * joints[static_cast<std::size_t>(j)];
    cb += w * targets[static_cast<std::size_t>(j)];
  }
  ca /= wsum;
  cb /= wsum;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (int j : use)
    H += weights[static_cast<std::size_t>(j)] * (joints[static_cast<std::size_t>(j)] - ca) * (targets[static_cast<std::size_t>(j)] - cb).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
  const Eigen::Matrix3d Q = svd.matrixV() * D * svd.matrixU().transpose();
  // target = Q joint + d; with joint = Rg X + J0 + t: Rg' = Q Rg, t' = Q (J0 + t) + d - J0.
  const Eigen::Vector3d d = cb - Q * ca;
  Pose51 out = start;
  const Eigen::Vector3d w0 = start.head<3>();
  out.head<3>() = geometry::axisAngleFromRotation(Q * geometry::rotationFromAxisAngle(w0));
  const Eigen::Vector3d& J0 = jm.mano.restJoints[0];
  out.tail<3>() = Q * (J0 + start.tail<3>()) + d - J0;
  return out;
}

// The keypoint terms (eq. 7), the pose prior (eq. 4) and the temporal tie, on one pose block.
void addKeypointTerms(ceres::Problem& problem, double* pose, const Shaped& jm, const FitParams& params, const Targets& targets,
                      const Weights& weights, const std::optional<Pose51>& previous,
                      const std::vector<JointObservation2D>& observations) {
  std::vector<JointTerm> terms;
  std::vector<PixelTerm> pixels;
  const double wsum = std::accumulate(weights.begin(), weights.end(), 0.0);
  for (int j = 0; j < 21; ++j) {
    const double w = weights[static_cast<std::size_t>(j)];
    if (w > 0) terms.push_back({j, targets[static_cast<std::size_t>(j)], 1000 * std::sqrt(w / wsum)});
  }
  double osum = 0;
  for (const auto& o : observations) osum += o.weight;
  if (params.reprojection > 0 && osum > 0)
    for (const auto& o : observations) {
      if (o.weight == 0) continue;
      pixels.push_back({o.camera.projectionMatrix(), o.joint, o.pixel, std::sqrt(params.reprojection * o.weight / osum)});
    }
  problem.AddResidualBlock(new KeypointCost(jm.surface, jm.mano, std::move(terms), std::move(pixels)), nullptr, pose);
  if (params.pose_prior > 0)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PosePrior, kManoPcaComponents, kManoPoseSize>(new PosePrior{std::sqrt(params.pose_prior)}),
                             nullptr, pose);
  if (previous && params.smoothness > 0)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Smoothness, kManoPoseSize, kManoPoseSize>(new Smoothness{*previous, std::sqrt(params.smoothness)}),
                             nullptr, pose);
}

ceres::Solver::Summary solve(ceres::Problem& problem, int maxIterations, double tolerance) {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;  // 51 unknowns: J^T J is small
  options.max_num_iterations = maxIterations;
  options.function_tolerance = tolerance;
  options.parameter_tolerance = 1e-8;
  options.num_threads = 1;  // frames and hands are the unit of parallel work
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  return summary;
}

int iterationsOf(const ceres::Solver::Summary& s) { return s.num_successful_steps + s.num_unsuccessful_steps; }

}  // namespace

ManoFitter::ManoFitter(const ManoModel& model, FitParams params) : model_(model), params_(params), surface_(model) {}

FitResult ManoFitter::fitKeypoints(const Targets& targets, const Weights& weights, const Pose51& start, const std::array<double, 10>& betas,
                                   const std::optional<Pose51>& previous, const std::vector<JointObservation2D>& observations) const {
  FitResult result;
  result.pose51 = start;
  result.reason = checkInputs(targets, weights, start, betas, previous, observations, params_.min_joints);
  if (!result.reason.empty()) return result;
  const Shaped jm{surface_, shapeMano(model_, betas)};
  Pose51 pose = start;
  const bool far = meanJointError(jm, pose, targets, weights) > params_.rigid_start_threshold;
  if (far) pose = rigidStart(jm, pose, targets, weights);

  ceres::Problem problem;
  addKeypointTerms(problem, pose.data(), jm, params_, targets, weights, previous, observations);
  const auto summary = solve(problem, far ? params_.max_iterations_far : params_.max_iterations, params_.function_tolerance);
  result.iterations = iterationsOf(summary);
  if (summary.termination_type == ceres::FAILURE || !pose.allFinite()) {
    result.reason = "the solver failed: " + summary.message;
    return result;
  }
  result.pose51 = pose;
  result.mean_joint_error_m = meanJointError(jm, pose, targets, weights);
  result.ok = true;
  return result;
}

FitResult ManoFitter::fitWithSurface(const Targets& targets, const Weights& weights, const std::vector<Eigen::Vector3f>& handPoints,
                                     const Pose51& start, const std::array<double, 10>& betas, const std::optional<Pose51>& previous,
                                     const std::vector<JointObservation2D>& observations) const {
  FitResult result;
  result.pose51 = start;
  result.reason = checkInputs(targets, weights, start, betas, previous, observations, params_.min_joints);
  if (!result.reason.empty()) return result;
  const Shaped jm{surface_, shapeMano(model_, betas)};
  const ShapedMano& shaped = jm.mano;
  Pose51 pose = start;
  const bool far = meanJointError(jm, pose, targets, weights) > params_.rigid_start_threshold;
  if (far) pose = rigidStart(jm, pose, targets, weights);

  std::vector<Eigen::Vector3d> points;
  const std::size_t stride = params_.max_surface_points > 0 ? handPoints.size() / static_cast<std::size_t>(params_.max_surface_points) + 1 : 1;
  for (std::size_t i = 0; i < handPoints.size(); i += stride)
    if (handPoints[i].allFinite()) points.push_back(handPoints[i].cast<double>());

  std::vector<int> all(kManoVertices);
  std::iota(all.begin(), all.end(), 0);
  RowMatrixX3<double> posed;
  // Matches of the points to the mesh at `pose`; the robust weights are those of this round's
  // start (iteratively reweighted least squares: a loss on one block would act on the sum).
  auto match = [&](std::vector<SurfaceMatch>& matches, double& sumSquared) {
    posedVertices(surface_, shaped, pose.data(), all, posed, nullptr);
    matches = matchSurfacePoints(surface_, posed, points, params_.surface_max_distance, params_.surface_huber, params_.surface, &sumSquared);
  };

  std::vector<SurfaceMatch> matches;
  double sumSquared = 0;
  for (int round = 0; round < params_.surface_rounds; ++round) {
    match(matches, sumSquared);
    ceres::Problem problem;
    addKeypointTerms(problem, pose.data(), jm, params_, targets, weights, previous, observations);
    if (!matches.empty() && params_.surface > 0)
      problem.AddResidualBlock(makeSurfacePointsCost(surface_, shaped, matches), nullptr, pose.data());
    const auto summary = solve(problem, matches.empty() ? (far ? params_.max_iterations_far : params_.max_iterations) : params_.surface_iterations, params_.function_tolerance);
    result.iterations += iterationsOf(summary);
    if (summary.termination_type == ceres::FAILURE || !pose.allFinite()) {
      result.reason = "the solver failed: " + summary.message;
      return result;
    }
    if (matches.empty()) break;  // no surface: pass (a) alone
  }
  match(matches, sumSquared);
  result.pose51 = pose;
  result.mean_joint_error_m = meanJointError(jm, pose, targets, weights);
  result.surface_points = static_cast<int>(matches.size());
  result.rms_surface_m = matches.empty() ? 0 : std::sqrt(sumSquared / static_cast<double>(matches.size()));
  result.ok = true;
  return result;
}

}  // namespace hocap::hands
