#pragma once
// `hocap bench` entry of hand-detect: hand-landmarks, MediaPipe Hands frames/s over the 8
// RealSense views (one detector per thread, as the stage runs it) next to one detector taking
// the images one after another, on opencv-doc's real hand photo at RealSense size.
#include <nlohmann/json.hpp>
#include <vector>

namespace hocap::cli {

std::vector<nlohmann::json> benchLandmarks();

}  // namespace hocap::cli
