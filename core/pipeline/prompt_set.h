#pragma once
// The annotator's prompts as an editable document: <seq>/processed/studio/prompts.json in the
// contracts' shape, {"objects": {"<id>": [{"serial", "frame", "points": [[u, v, 1|0], ...]}]}},
// plus "absent": {"<id>": [[A, B], ...]}, the half-open frame ranges where the annotator said
// an object is not in the scene (other readers ignore the extra key).
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/frame_range.h"

namespace hocap::pipeline {

struct PromptPoint {
  double u = 0, v = 0;  // full-resolution pixels of the clicked view
  bool positive = true;
  bool operator==(const PromptPoint&) const = default;
};

// The clicks on one object in one view of one frame.
struct PromptEntry {
  std::string serial;
  int frame = 0;
  std::vector<PromptPoint> points;
  bool operator==(const PromptEntry&) const = default;
};

class PromptSet {
 public:
  // A missing file is an empty set; a malformed one throws io::FormatError naming the file.
  // With the recording's `numFrames` (>= 0), a click or an absent range past its frames is
  // malformed too.
  static PromptSet read(const std::filesystem::path& file, int numFrames = -1);
  static PromptSet fromJson(const nlohmann::json& j, const std::filesystem::path& file, int numFrames = -1);
  nlohmann::json toJson() const;
  void write(const std::filesystem::path& file) const;  // atomic

  // The entry of (object, view, frame), created empty when asked to.
  const PromptEntry* entry(const std::string& object, const std::string& serial, int frame) const;
  PromptEntry& entryFor(const std::string& object, const std::string& serial, int frame);
  // Every entry of an object, in file order.
  const std::vector<PromptEntry>& entries(const std::string& object) const;
  std::vector<std::string> objects() const;  // those with at least one click

  void addPoint(const std::string& object, const std::string& serial, int frame, PromptPoint p);
  // The click nearest (u, v) within `radius` px in that view and frame, as (object, index).
  std::optional<std::pair<std::string, int>> pointNear(const std::string& serial, int frame, double u, double v, double radius) const;
  void movePoint(const std::string& object, const std::string& serial, int frame, int index, double u, double v);
  void removePoint(const std::string& object, const std::string& serial, int frame, int index);

  const std::vector<FrameRange>& absent(const std::string& object) const;
  // Adds a range (merged with those it touches) or, with remove, cuts it out of the ranges.
  void markAbsent(const std::string& object, FrameRange range, bool remove = false);
  bool isAbsent(const std::string& object, int frame) const;

  int pointCount() const;
  bool operator==(const PromptSet&) const = default;

 private:
  void prune(const std::string& object);  // drops entries left without points
  std::map<std::string, std::vector<PromptEntry>> objects_;
  std::map<std::string, std::vector<FrameRange>> absent_;
};

}  // namespace hocap::pipeline
