#pragma once
// SdfTracker: the paper's per-frame object refinement (its eq. 3): minimise the squared signed
// distance of the fused, segmented points to the object's surface, plus lambda1 times the
// squared change from a reference pose (the previous frame's, or where the last two frames say
// the object is going). Points beyond a band around the current surface are dropped, the band
// narrowing from wide to the reference's 1 cm.
//
// Solved by Levenberg-Marquardt on SE(3) with the 6x6 normal equations summed point by point:
// six unknowns need neither a sparse solver nor a stored 10k x 7 Jacobian, which is what most
// of Ceres' time on this problem went to. The robust (Huber) weights are recomputed at every
// iterate, not frozen at the band's start, so a point that was far only because the start was
// off counts fully once the pose is right.
//
// The initial estimate (object-init's pose, `prior`) is a start and a gate, not a target: a
// quadratic pull toward it biased every frame by a share of object-init's own error. It now
// acts only (a) beyond a gate around it, where it stops a flip into a wrong minimum tens of
// degrees away, and (b) along directions the points do not determine (a cylinder's turn about
// its axis), found from the curvature of the data term itself. Within the gate, along every
// direction the depth determines, the depth alone decides.
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "sdf/sdf_grid.h"

namespace hocap::objects {

struct TrackerParams {
  std::vector<double> bands_m = {0.03, 0.01};  // one solve per band, widest first
  int iterations_per_band = 10;
  // lambda1, per point (the loss is a mean). Weak: the reference is a prediction, and a motion
  // that changes speed is pulled toward it; 1e-3 added 1 deg of lag at 5 deg/frame turns.
  double smoothness = 1e-4;
  // The tie to `prior`, per point: on the excess beyond the gate and on the directions the
  // data leaves undetermined (as the quadratic tie it replaces: per half-angle^2 and m^2).
  double prior_weight = 1e-2;
  double prior_gate_deg = 5.0;  // object-init's errors reach 3 deg; flips are tens of degrees
  double prior_gate_m = 0.01;
  // A direction whose curvature (per point, rotations as the motion of the points' spread) is
  // below this share of the strongest one's is undetermined by the points.
  double ambiguity = 0.01;
  double huber_m = 0.004;     // robust loss on the SDF residual; 0 for plain least squares
  int min_points = 30;
};

struct TrackResult {
  bool ok = false;
  std::string reason;  // when !ok
  Eigen::Isometry3d world_from_object = Eigen::Isometry3d::Identity();
  double rms_sdf_m = 0;         // over the points within the last band at the result
  double inlier_fraction = 0;   // those / given
  int points = 0;               // those
  int iterations = 0;           // LM steps tried, all bands
  // Mean over all given points of min(SDF^2, last band^2) at the result (m^2): the data term
  // with the same points and the same cap for every start, so results from different starts
  // (and frames' neighbours) compare.
  double score = 0;
};

class SdfTracker {
 public:
  SdfTracker(const sdf::SdfGrid& grid, TrackerParams params = {});
  // All three are world_from_object. The solver starts from worldFromObjectStart; the
  // smoothness term pulls toward worldFromObjectReference (the previous frame's result or a
  // prediction from it); worldFromObjectInitial (object-init's estimate) is the gate and the
  // hold of undetermined directions (see above).
  TrackResult track(const std::vector<Eigen::Vector3f>& worldPoints, const Eigen::Isometry3d& worldFromObjectStart,
                    const std::optional<Eigen::Isometry3d>& worldFromObjectReference,
                    const std::optional<Eigen::Isometry3d>& worldFromObjectInitial = std::nullopt) const;
  const TrackerParams& params() const { return params_; }

 private:
  const sdf::SdfGrid& grid_;
  TrackerParams params_;
};

}  // namespace hocap::objects
