#pragma once
// The float arrays stage results are kept in while a stage runs (poses_o, poses_m, joints):
// a range run starts from the earlier result, so that frames outside the range stay as they were.
#include <filesystem>
#include <vector>

#include "pipeline/stage.h"

namespace hocap::pipeline {

// Replaces `into` by the array at `path` if it exists with exactly `shape`; an unreadable or
// misshapen one is reported in `report` (it goes to backup when the stage writes over it).
void keepEarlier(const std::filesystem::path& path, const std::vector<std::size_t>& shape, std::vector<float>& into, StageReport& report);

}  // namespace hocap::pipeline
