#pragma once
// The results a stage keeps while it runs (poses_o, poses_m, joints, poses_pv): a range run
// starts from the earlier result, so that frames outside the range stay as they were.
#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/stage.h"

namespace hocap::pipeline {

// Replaces `into` by what `read` makes of the file at `path`, when there is one. An unreadable
// one is reported in `report` and `into` stays (the file goes to backup when the stage writes
// over it), so the frames outside the range hold the stage's starting values.
template <typename T, typename Read>
void keepEarlier(const std::filesystem::path& path, T& into, StageReport& report, Read read) {
  if (!std::filesystem::exists(path)) return;
  try {
    into = read(path);
  } catch (const std::exception& e) {
    report.failures.push_back({-1, "", std::string("earlier result unreadable, replaced: ") + e.what()});
  }
}

// A float array of exactly `shape`.
void keepEarlier(const std::filesystem::path& path, const std::vector<std::size_t>& shape, std::vector<float>& into, StageReport& report);

}  // namespace hocap::pipeline
