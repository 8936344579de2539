#pragma once
// `hocap bench` entry of the dataset quality scan: qa-scan (seconds per recording of 300 frames
// x 8 views), next to reading every depth image and label file of it once, in the bench JSON shape.
#include <nlohmann/json.hpp>
#include <vector>

namespace hocap::cli {

std::vector<nlohmann::json> benchQa();

}  // namespace hocap::cli
