#pragma once
// Left and right exchanged over a stretch: at its first and last frame both hands jump, each
// onto where the other just was. Per frame, the motion if each hand stayed itself is compared
// with the motion if they traded places; a frame where trading explains the motion far better
// than staying is a boundary. Between boundaries the hands alternate between two labellings,
// and the one that holds for fewer frames is the swapped one (a tracker that swaps hands does
// so for a while, not for most of a recording).
#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "qa/finding.h"

namespace hocap::qa {

struct HandSwapParams {
  double min_jump_m = 0.05;  // both hands' motion over one frame, summed, if they stayed themselves
  double max_ratio = 0.25;   // trading places must explain the motion this much better
};

// `wrist[side][f]`: side 0 right, 1 left; empty where that hand has no pose. One finding per
// side for every swapped stretch.
std::vector<Finding> handSwaps(const std::array<std::vector<std::optional<Eigen::Vector3d>>, 2>& wrist, const HandSwapParams& params = {});

}  // namespace hocap::qa
