#pragma once
// Jitter: poses going back and forth far past the track's own motion. A hard start or stop
// has one large second difference; a pose off the path has three that turn back (+e, -2e, +e).
// Per frame, the back-and-forth part of the second differences of translation (mm) and of the
// rotation steps (deg) is scored against its median and MAD over the track, and frames past
// the threshold form the stretches reported.
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "qa/finding.h"

namespace hocap::qa {

struct JitterParams {
  double min_score = 12;          // robust z-score (MADs past the median) of a finding
  double min_translation_mm = 1;  // and at least this much back and forth (mm per frame^2) ...
  double min_rotation_deg = 0.75; // ... or this much (deg per frame^2): sensor noise is not jitter
  // The smallest spread scored against: an annotation without noise (synthetic ground truth, a
  // heavily smoothed fit) has none, and its sub-millimetre wobbles are no jitter.
  double floor_mm = 0.2;
  double floor_deg = 0.05;
  int merge_gap = 3;              // flagged frames this close form one stretch
};

// `worldFromTrack[f]`: the track's pose at frame f, empty where unset.
std::vector<Finding> poseJitter(const std::string& track, const std::vector<std::optional<Eigen::Isometry3d>>& worldFromTrack,
                                const JitterParams& params = {});

}  // namespace hocap::qa
