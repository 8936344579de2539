#pragma once
// Per-frame quality of a stage (the contract's quality.json): per track (object id, "right",
// "left") and metric, one value or null per frame. The timeline draws these. A range run
// replaces only its frames in an existing file.
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/frame_range.h"

namespace hocap::pipeline {

class QualityTable {
 public:
  QualityTable(std::string stage, int numFrames) : stage_(std::move(stage)), numFrames_(numFrames) {}

  void setUnit(const std::string& metric, const std::string& unit) { units_[metric] = unit; }
  void set(const std::string& track, const std::string& metric, int frame, double value);
  std::optional<double> get(const std::string& track, const std::string& metric, int frame) const;
  const std::string& stage() const { return stage_; }
  int numFrames() const { return numFrames_; }

  nlohmann::json toJson() const;
  // Refuses (io::FormatError naming `file`) a malformed table and a num_frames other than the
  // recording's `numFrames`; with numFrames < 0 (not known), one longer than the file's longest
  // series: each series is allocated num_frames long, never by a number alone.
  static QualityTable fromJson(const nlohmann::json& j, const std::filesystem::path& file = {}, int numFrames = -1);
  // Frames of `range` from this table; the rest from `previous` (an earlier run's file).
  QualityTable mergedOver(const QualityTable& previous, const FrameRange& range) const;

 private:
  std::string stage_;
  int numFrames_;
  std::map<std::string, std::map<std::string, std::vector<std::optional<double>>>> tracks_;
  std::map<std::string, std::string> units_;
};

}  // namespace hocap::pipeline
