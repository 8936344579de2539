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
  int frame_threads = 1;  // a recording's frames at once (scanRecordings sets it)
  JitterParams jitter;
  std::filesystem::path cache_dir;  // the objects' baked fields; empty: pipeline::defaultCacheDir()
  std::filesystem::path mano_dir;   // --mano-dir: where the MANO models are looked for first
  // Recordings whose files did not change since their last scan keep its findings
  // (processed/qa/, scan_cache.h) ...
  bool reuse = true;
  // ... and each scanned one's are written there, with its qa_frames.csv.
  bool remember = true;
  const std::atomic<bool>* cancel = nullptr;
  std::function<void(int done, int total)> progress;  // from the scanning threads
};

// Folders holding a meta.yaml (or a v1 meta.json), the given ones included, in path order.
std::vector<std::filesystem::path> findRecordings(const std::vector<std::filesystem::path>& roots);

RecordingFindings scanRecording(const std::filesystem::path& folder, const ScanOptions& options = {});
struct ScanResult {
  std::vector<RecordingFindings> recordings;  // ranked (rank())
  int scanned = 0;  // of them, scanned now
  int reused = 0;   // and unchanged since their last scan
};
// Recordings not reached before a cancel are left out. Adds the dataset's own findings (a
// subject's hand shape across its recordings).
ScanResult scanRecordings(const std::vector<std::filesystem::path>& folders, const ScanOptions& options = {});

}  // namespace hocap::qa
