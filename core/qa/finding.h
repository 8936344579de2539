#pragma once
// What `hocap qa` reports: a finding is something a reviewer should look at before a dataset
// is released, found without ground truth (kind, track, half-open frames, a score of how far
// past the recording's robust spread it lies, one line of detail); a recording's score is its
// worst finding's. The JSON shape is the contract's (architecture.md, qa).
#include <filesystem>
#include <map>
#include <optional>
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
inline constexpr const char* kHandSwap = "hand_swap";
inline constexpr const char* kPoseVsDepth = "pose_vs_depth";
inline constexpr const char* kLabel2d = "label_2d";
inline constexpr const char* kHandShape = "hand_shape";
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
  int frames = 0;  // the recording's, 0 if it could not be read
  std::vector<Finding> findings;  // highest score first
  std::vector<std::string> notes;  // what could not be checked, and why
  // The per-frame signs behind the findings, for the report's plots ("depth_mm right", ...);
  // not part of the JSON contract.
  std::map<std::string, std::vector<std::optional<double>>> signs;
  std::vector<std::string> tracks;  // objects, hands, views: the columns of qa_frames.csv
  double score() const { return findings.empty() ? 0.0 : findings.front().score; }
};

// Sorts findings within each recording and the recordings, highest score first (ties: by path,
// so the order does not depend on the threads).
void rank(std::vector<RecordingFindings>& recordings);
nlohmann::json toJson(const std::vector<RecordingFindings>& recordings);
// One recording as in the contract's list; with `signs`, its per-frame signs too (the scan's
// cache keeps them for the report).
nlohmann::json toJson(const RecordingFindings& recording, bool signs = false);
// Back from toJson(recording, ...); throws nlohmann::json::exception on another shape.
RecordingFindings recordingFromJson(const nlohmann::json& j);
// The same as CSV, a finding a row (recording, recording_score, kind, track, serial, begin, end,
// score, detail), for a spreadsheet or a release's QA table.
std::string toCsv(const std::vector<RecordingFindings>& recordings);
bool hasFileFinding(const std::vector<RecordingFindings>& recordings);

}  // namespace hocap::qa
