#pragma once
// Penetration: stretches where a hand's posed vertices lie deeper inside an object than contact
// allows (the joint stage brings this to a fraction of a mm; a hand fitted through an object
// shows as centimetres).
#include <optional>
#include <string>
#include <vector>

#include "qa/finding.h"

namespace hocap::qa {

struct PenetrationParams {
  double min_depth_m = 0.005;  // deeper than a fingertip's soft tissue gives
  int merge_gap = 3;           // frames this close form one stretch
};

// `depthM[f]`: the deepest vertex of the hand `track` inside any object at frame f (m), empty
// where there is no pose. Scored 12 at the threshold, in proportion to the depth beyond.
std::vector<Finding> penetrationStretches(const std::string& track, const std::vector<std::optional<double>>& depthM, const PenetrationParams& params = {});

}  // namespace hocap::qa
