#pragma once
// The dataset quality scan (hocap qa): every recording under the given folders, each checked
// without ground truth from what a release holds (the root poses or the pipeline's results,
// the frame and annotation files), findings ranked over the whole dataset. A recording that
// cannot be read is a finding of kind `file`, never a failed scan.
#include <atomic>
#include <filesystem>
#include <functional>
#include <vector>

#include "qa/finding.h"
#include "qa/pose_jitter.h"

namespace hocap::qa {

struct ScanOptions {
  int threads = 0;  // recordings scanned at once; 0: one per core
  JitterParams jitter;
  std::filesystem::path cache_dir;  // the objects' baked fields; empty: pipeline::defaultCacheDir()
  const std::atomic<bool>* cancel = nullptr;
  std::function<void(int done, int total)> progress;  // from the scanning threads
};

// Folders holding a meta.yaml (or a v1 meta.json), the given ones included, in path order.
std::vector<std::filesystem::path> findRecordings(const std::vector<std::filesystem::path>& roots);

RecordingFindings scanRecording(const std::filesystem::path& folder, const ScanOptions& options = {});
// Ranked (rank()); recordings not reached before a cancel are left out.
std::vector<RecordingFindings> scanRecordings(const std::vector<std::filesystem::path>& folders, const ScanOptions& options = {});

}  // namespace hocap::qa
