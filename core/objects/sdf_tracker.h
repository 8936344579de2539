#pragma once
// SdfTracker: the paper's per-frame object refinement (its eq. 3): minimise the squared signed
// distance of the fused, segmented points to the object's surface, plus lambda1 times the
// squared change of quaternion and translation from the previous frame. Solved with Ceres'
// Levenberg-Marquardt on a grid baked once per mesh (the reference re-evaluates an unsigned
// point-to-mesh distance with thousands of Adam steps). Points beyond a band around the
// current surface are dropped, the band narrowing from wide to the reference's 1 cm.
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "sdf/sdf_grid.h"

namespace hocap::objects {

struct TrackerParams {
  std::vector<double> bands_m = {0.03, 0.01};  // one solve per band, widest first
  int iterations_per_band = 8;
  double smoothness = 1e-3;   // lambda1, per point (the loss is a mean)
  // A weak tie to the initial pose (the reference's w_reg): it holds what the points cannot
  // say, such as the turn of a cylinder about its axis, and barely moves anything else.
  double prior_weight = 1e-2;
  double huber_m = 0.004;     // robust loss on the SDF residual; 0 for plain least squares
  int min_points = 30;
};

struct TrackResult {
  bool ok = false;
  std::string reason;  // when !ok
  Eigen::Isometry3d world_from_object = Eigen::Isometry3d::Identity();
  double rms_sdf_m = 0;         // over the points kept in the last band
  double inlier_fraction = 0;   // kept / given
  int points = 0;               // kept
  int iterations = 0;
};

class SdfTracker {
 public:
  SdfTracker(const sdf::SdfGrid& grid, TrackerParams params = {});
  // `start`: where the solver starts; `previous`: the last frame's result (smoothness);
  // `prior`: the initial estimate the result stays weakly tied to.
  TrackResult track(const std::vector<Eigen::Vector3f>& worldPoints, const Eigen::Isometry3d& start,
                    const std::optional<Eigen::Isometry3d>& previous,
                    const std::optional<Eigen::Isometry3d>& prior = std::nullopt) const;
  const TrackerParams& params() const { return params_; }

 private:
  const sdf::SdfGrid& grid_;
  TrackerParams params_;
};

}  // namespace hocap::objects
