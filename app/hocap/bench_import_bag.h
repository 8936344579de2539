#pragma once
// `hocap bench` entries of `hocap import-bag`: seconds of import per second of recording, for
// a rig bag with compressed and with raw colour, next to an import with one encoder thread that decodes and
// re-encodes every colour image (what a cv_bridge + imwrite script does), in the same run.
#include <nlohmann/json.hpp>
#include <vector>

namespace hocap::cli {

std::vector<nlohmann::json> benchImportBag();

}  // namespace hocap::cli
