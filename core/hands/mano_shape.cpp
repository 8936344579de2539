// Ceres lives here and in few other files: its templates are heavy on a 2-core build machine.
#include "hands/mano_shape.h"

#include <ceres/ceres.h>

#include <cmath>

#include "hands/mano_forward.h"

namespace hocap::hands {
namespace {

constexpr int B = kManoShapes;
using Jet10 = ceres::Jet<double, B>;
using Betas = std::array<double, 10>;

// One frame's residuals as functions of the shared betas and the frame's pose, for fixed
// matches of its points to triangles: the keypoint terms (eq. 7, mm) and the point-to-plane
// surface terms of the pose fit, each a mean, the frame scaled by 1/sqrt(frames). Solving the
// betas and all poses together, not in turns: shape and pose trade off along a long valley
// (a wider palm or spread fingers), and alternating steps crawl down it.
struct FrameResidual {
  const ManoModel* model;
  std::vector<std::pair<int, Eigen::Vector3d>> joints;  // MediaPipe index, target
  std::vector<double> jointScale;
  std::vector<SurfaceMatch> matches;                     // weight = the residual's squared scale / 1e6

  template <typename T>
  bool operator()(const T* betas, const T* pose, T* r) const {
    const ManoOutputT<T> out = manoForward<T>(*model, pose, betas);
    for (std::size_t i = 0; i < joints.size(); ++i)
      for (int a = 0; a < 3; ++a) *r++ = jointScale[i] * (out.joints21(joints[i].first, a) - joints[i].second[a]);
    for (const SurfaceMatch& m : matches) {
      T d(0);
      for (int a = 0; a < 3; ++a) {
        T c(0);
        for (int k = 0; k < 3; ++k) c += m.barycentric[k] * out.vertices(m.vertex[static_cast<std::size_t>(k)], a);
        d += m.normal[a] * (m.point[a] - c);
      }
      *r++ = 1000 * std::sqrt(m.weight) * d;
    }
    return true;
  }
};

struct Prior {  // sqrt(w) x on the first n entries from `offset`: beta's and eq. 4's priors
  double scale;
  int offset;
  template <typename T>
  bool operator()(const T* x, T* r) const {
    for (int k = 0; k < (offset == 0 ? B : kManoPcaComponents); ++k) r[k] = scale * x[offset + k];
    return true;
  }
};

FrameResidual* frameResidual(const ManoSurfaceModel& surface, const ShapeFrame& f, const Pose51& pose, const Betas& betas, const FitParams& fit,
                             double frameScale) {
  auto* res = new FrameResidual{surface.model, {}, {}, {}};
  double wsum = 0;
  for (double w : f.weights) wsum += w;
  for (int j = 0; j < 21; ++j) {
    const double w = f.weights[static_cast<std::size_t>(j)];
    if (!(w > 0) || !f.targets[static_cast<std::size_t>(j)].allFinite()) continue;
    res->joints.emplace_back(j, f.targets[static_cast<std::size_t>(j)]);
    res->jointScale.push_back(frameScale * 1000 * std::sqrt(w / wsum));
  }
  const ShapedMano shaped = shapeMano(*surface.model, betas);
  std::vector<int> all(kManoVertices);
  for (int v = 0; v < kManoVertices; ++v) all[static_cast<std::size_t>(v)] = v;
  RowMatrixX3<double> posed;
  posedVertices(surface, shaped, pose.data(), all, posed, nullptr);
  std::vector<Eigen::Vector3d> points;
  for (const auto& q : f.handPoints) points.push_back(q.cast<double>());
  res->matches = matchSurfacePoints(surface, posed, points, fit.surface_max_distance, fit.surface_huber, frameScale * frameScale * fit.surface);
  return res;
}

}  // namespace

ShapeCalibration calibrateShape(const ManoModel& model, const std::vector<ShapeFrame>& frames, int iterations, const ShapeParams& params) {
  ShapeCalibration result;
  if (frames.empty()) {
    result.reason = "no frames to calibrate the shape from";
    return result;
  }
  const ManoFitter fitter(model, params.fit);
  const ManoSurfaceModel surface(model);
  std::vector<Pose51> poses;
  for (const auto& f : frames) poses.push_back(f.startPose);
  Betas betas{};
  const double frameScale = 1 / std::sqrt(static_cast<double>(frames.size()));

  auto fitPoses = [&](std::vector<double>* jointErr, std::vector<double>* surfRms) {
    int good = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const auto& f = frames[i];
      const FitResult r = fitter.fitWithSurface(f.targets, f.weights, f.handPoints, poses[i], betas);
      if (r.ok) poses[i] = r.pose51, ++good;
      if (jointErr) jointErr->push_back(r.ok ? r.mean_joint_error_m : std::nan(""));
      if (surfRms) surfRms->push_back(r.ok ? r.rms_surface_m : std::nan(""));
    }
    return good;
  };

  // Poses for the mean shape first, so that the joint solve starts in the right basin.
  if (fitPoses(nullptr, nullptr) == 0) {
    result.reason = "no frame's pose could be fitted";
    return result;
  }
  for (int it = 0; it < iterations; ++it) {
    ceres::Problem problem;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      FrameResidual* res = frameResidual(surface, frames[i], poses[i], betas, params.fit, frameScale);
      const int n = static_cast<int>(3 * res->joints.size() + res->matches.size());
      if (n == 0) {
        delete res;
        continue;
      }
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<FrameResidual, ceres::DYNAMIC, B, kManoPoseSize>(res, n), nullptr, betas.data(),
                               poses[i].data());
      if (params.fit.pose_prior > 0)
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Prior, kManoPcaComponents, kManoPoseSize>(
                                     new Prior{frameScale * std::sqrt(params.fit.pose_prior), 3}),
                                 nullptr, poses[i].data());
    }
    if (params.beta_prior > 0)
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Prior, B, B>(new Prior{std::sqrt(params.beta_prior), 0}), nullptr, betas.data());
    ceres::Solver::Options options;
    // The poses are independent given the betas: eliminate them first (Schur complement).
    options.linear_solver_type = ceres::DENSE_SCHUR;
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    for (auto& p : poses) ordering->AddElementToGroup(p.data(), 0);
    ordering->AddElementToGroup(betas.data(), 1);
    options.linear_solver_ordering = ordering;
    options.max_num_iterations = params.iterations_per_round;
    options.function_tolerance = 1e-6;
    options.num_threads = 1;
    options.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    if (summary.termination_type == ceres::FAILURE) {
      result.reason = "the shape solve failed: " + summary.message;
      return result;
    }
    result.iterations = it + 1;
  }
  fitPoses(&result.joint_error_m, &result.surface_rms_m);
  result.betas = betas;
  result.poses = poses;
  result.ok = true;
  return result;
}

}  // namespace hocap::hands
