#pragma once
// `hocap bench` entry of the hololens stage: pv-refine (frames/s), PvPoseRefiner next to the
// reference's pose selection (the best of the last raw poses by mask IoU + Dice), with both
// errors against ground truth, in the bench JSON shape.
#include <nlohmann/json.hpp>
#include <vector>

namespace hocap::cli {

std::vector<nlohmann::json> benchPvRefine();

}  // namespace hocap::cli
