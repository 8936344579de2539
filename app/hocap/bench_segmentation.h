#pragma once
// `hocap bench` entry of segment: segmentation, the built-in PromptSegmenter's frames/s over the
// 8 RealSense views of a synthetic recording, next to OpenCV's grabCut run per frame and view
// from the last mask, with both methods' mean IoU against the ground-truth masks.
#include <nlohmann/json.hpp>
#include <vector>

namespace hocap::cli {

std::vector<nlohmann::json> benchSegmentation();

}  // namespace hocap::cli
