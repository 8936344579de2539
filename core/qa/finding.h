#pragma once
// What `hocap qa` reports: a finding is something a reviewer should look at before a dataset
// is released, found without ground truth (kind, track, half-open frames, a score of how far
// past the recording's robust spread it lies, one line of detail); a recording's score is its
// worst finding's. The JSON shape is the contract's (architecture.md, qa).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pipeline/frame_range.h"

namespace hocap::qa {

namespace kind {
inline constexpr const char* kJitter = "jitter";
inline constexpr const char* kFile = "file";
inline constexpr const char* kCalibration = "calibration";
inline constexpr const char* kPenetration = "penetration";
}  // namespace kind

struct Finding {
  std::string kind;
  std::string track;   // object id, right, left, or a serial
  std::string serial;  // the view, where one
  pipeline::FrameRange frames;
  double score = 0;
  std::string detail;
};

struct RecordingFindings {
  std::filesystem::path path;
  std::vector<Finding> findings;  // highest score first
  std::vector<std::string> notes;  // what could not be checked, and why
  double score() const { return findings.empty() ? 0.0 : findings.front().score; }
};

// Sorts findings within each recording and the recordings, highest score first (ties: by path,
// so the order does not depend on the threads).
void rank(std::vector<RecordingFindings>& recordings);
nlohmann::json toJson(const std::vector<RecordingFindings>& recordings);
bool hasFileFinding(const std::vector<RecordingFindings>& recordings);

}  // namespace hocap::qa
