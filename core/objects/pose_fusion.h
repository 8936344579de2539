#pragma once
// One object's pose per frame from the per-view estimates (the paper's "pose consistency
// across views": FoundationPose tracks the object in each camera; the caller has already turned
// every cam_from_object into world_from_object with the calibration). Views that are missing,
// not finite or outside the table's work volume are dropped; the remaining poses vote by RANSAC
// consensus, every view pose (and the previous frame's pose, when all views are close to it)
// being one hypothesis; the result is the average of the winning consensus. Too few views, or
// a noisy frame without a consensus, keep the previous frame's pose.
// Symmetric objects: poses that differ by one of the object's symmetries are the same pose, so
// they agree and are averaged after turning each to its equivalent closest to the hypothesis;
// the fused pose is then the equivalent closest to the previous frame's, so that a bottle's
// free angle about its axis does not jump from frame to frame (the smoothness term after us
// would fight it).
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "geometry/depth_points.h"
#include "objects/object_symmetry.h"

namespace hocap::objects {

struct FusionParams {
  int min_views = 3;                     // valid views needed, and the smallest consensus trusted
  double rotation_threshold_deg = 2.0;   // a view agrees with a hypothesis within this angle...
  double translation_threshold_m = 0.03; // ...and this distance (both must hold); must be > 0
  double noisy_fraction = 0.2;           // more outlier views than this: the frame is "noisy"
  geometry::AlignedBox volume = geometry::hocapWorkVolume();  // a pose's translation must lie inside
  int max_hypotheses = 0;                // view hypotheses tried, in view order; 0: all
  Symmetry symmetry;                     // the object's (registry); none: poses taken literally
};

enum class FusionStatus {
  Fused,         // world_from_object is the average of `inliers`
  KeptPrevious,  // world_from_object is the previous frame's pose, unchanged
  Failed,        // no pose (world_from_object is the identity)
};

struct FusionResult {
  FusionStatus status = FusionStatus::Failed;
  Eigen::Isometry3d world_from_object = Eigen::Isometry3d::Identity();
  std::vector<int> inliers;  // indices into the input views, ascending; empty unless Fused
  int valid_views = 0;       // views left after dropping missing, non-finite and out-of-volume ones
  double confidence = 0;     // inliers / valid_views; 0 unless Fused
  std::string reason;        // what was dropped and why the status is what it is, for people
};

// worldFromObject[i]: view i's estimate, nothing when that view has none. `previous`: the
// fused (or kept) pose of the previous frame, nothing at the first frame or after a failure.
FusionResult fusePoses(const std::vector<std::optional<Eigen::Isometry3d>>& worldFromObject,
                       const std::optional<Eigen::Isometry3d>& previous, const FusionParams& p = {});

}  // namespace hocap::objects
