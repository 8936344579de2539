#pragma once
// `hocap bench` entry of the joint stage: joint-refine (frames/s), JointRefiner next to the
// reference's schedule (Adam, lr 1e-3, 50 steps) on the same loss, in the bench JSON shape.
#include <nlohmann/json.hpp>
#include <vector>

namespace hocap::cli {

std::vector<nlohmann::json> benchJointRefine();

}  // namespace hocap::cli
