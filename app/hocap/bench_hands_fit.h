#pragma once
// `hocap bench` entries of the MANO fit: mano-fit-keypoints, mano-fit-surface (fits/s) and
// mano-load (ms), each next to the reference's way, in the bench JSON shape.
#include <nlohmann/json.hpp>
#include <vector>

namespace hocap::cli {

std::vector<nlohmann::json> benchManoFit();

}  // namespace hocap::cli
