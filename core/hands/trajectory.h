#pragma once
// The hand joints over time after triangulation (the paper's 3D keypoint step): short gaps
// filled by linear interpolation, then every joint's coordinates smoothed by a cubic
// smoothing spline (Reinsch: the natural cubic spline through the smoothed values is
// continuous in first and second derivatives), then the bones set to their median length
// over the sequence (a hand's bones do not stretch; the reference enforces mean lengths).
#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

namespace hocap::hands {

using JointFrame = std::array<std::optional<Eigen::Vector3d>, 21>;  // MediaPipe order

struct TrajectoryParams {
  int max_gap = 15;           // frames; longer gaps stay empty
  // lambda of the spline, in frames^3 (0: interpolate): the most it may be. Per joint and
  // axis it is lowered until the spline stays within `noise_m` (RMS) of the measurements,
  // so that fast motion (a reach in a few frames) is kept while jitter is removed.
  double smoothing = 20.0;
  double noise_m = 0.002;
  double filled_weight = 0.2; // weight of an interpolated sample against a measured one
  bool bone_lengths = true;
};

// Parent of each of the 21 MediaPipe joints (-1 for the wrist).
const std::array<int, 21>& mediaPipeParents();

// Values at integer frames t of the cubic smoothing spline minimising
// sum_i w_i (y_i - f(t_i))^2 + lambda * int f''^2, knots at every frame (Reinsch 1967).
std::vector<double> smoothingSpline(const std::vector<double>& y, const std::vector<double>& w, double lambda);

// The same with the largest lambda in [lambda/1e4, lambda] whose weighted RMS departure
// from y is at most rmsLimit (Morozov's discrepancy principle), by bisection in log lambda.
std::vector<double> smoothingSplineWithin(const std::vector<double>& y, const std::vector<double>& w, double lambda, double rmsLimit);

// One hand's joints over the sequence, filled, smoothed and bone-corrected. `weights`
// (optional, same size) are per-sample confidences of the measured joints.
std::vector<JointFrame> fillAndSmooth(const std::vector<JointFrame>& raw, const TrajectoryParams& params = {},
                                      const std::vector<std::array<double, 21>>* weights = nullptr);

}  // namespace hocap::hands
