#pragma once
// The scan's memory, per recording in processed/qa/: its findings (findings.json) and its
// per-frame QA file (qa_frames.csv). A recording whose files did not change since its last scan
// is not scanned again: hundreds of recordings are scanned once and then only what changed.
// "Changed" is judged by a fingerprint of every file's path, size and modification time under
// the recording and the dataset's calibration and models, and of the scan's own version.
#include <filesystem>
#include <optional>
#include <string>

#include "qa/finding.h"
#include "qa/hand_shape.h"

namespace hocap::qa {

inline constexpr const char* kQaFolder = "processed/qa";  // under the recording
inline constexpr const char* kFindingsFile = "findings.json";
inline constexpr const char* kQaFramesFile = "qa_frames.csv";

std::string recordingFingerprint(const std::filesystem::path& folder);

struct CachedScan {
  RecordingFindings recording;
  std::optional<HandShape> shape;
};

// The last scan's result if its fingerprint is `fingerprint`; nothing when there is none, it is
// unreadable, or it was made of other files.
std::optional<CachedScan> readCachedScan(const std::filesystem::path& folder, const std::string& fingerprint);
// The last scan whatever files it was made of (the review window shows it until the next scan),
// with the fingerprint it was made of; nothing when there is none or it is unreadable.
std::optional<CachedScan> readLastScan(const std::filesystem::path& folder, std::string* fingerprint = nullptr);
// Atomically; throws std::runtime_error naming the file when it cannot be written (a read-only
// dataset: the caller notes it and goes on).
void writeCachedScan(const std::filesystem::path& folder, const std::string& fingerprint, const CachedScan& scan);

}  // namespace hocap::qa
