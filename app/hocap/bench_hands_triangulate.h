#pragma once
// `hocap bench` entries of the hand-triangulate stage: KeypointTriangulator next to the
// reference's pairwise-DLT scheme done with OpenCV, on the same synthetic detections.
#include <nlohmann/json.hpp>
#include <vector>

namespace hocap::cli {

// "hand-triangulation" (frames/s, one thread) and "hand-triangulation-error" (median mm).
std::vector<nlohmann::json> benchTriangulation();

}  // namespace hocap::cli
