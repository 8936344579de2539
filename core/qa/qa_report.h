#pragma once
// The dataset report of `hocap qa --report DIR`: one page a reviewer opens in a browser before a
// release. index.html ranks the recordings (worst first) and, per recording, shows its worst
// findings as thumbnails of the frame drawn with the annotation, its signs over time with the
// flagged stretches shaded, and the list of all its findings; beside it, per recording, the
// plots, thumbnails and a copy of its qa_frames.csv.
#include <atomic>
#include <filesystem>

#include "qa/dataset_scan.h"

namespace hocap::qa {

struct ReportOptions {
  int thumbnails = 3;  // per recording: its worst findings drawn
  int threads = 0;     // recordings drawn at once; 0: one per core
  std::filesystem::path mano_dir;  // as the scan's
  const std::atomic<bool>* cancel = nullptr;
};

// Throws std::runtime_error naming the file that cannot be written. A recording whose images
// cannot be read gets no thumbnails, never a failed report.
void writeReport(const std::filesystem::path& dir, const ScanResult& scan, const ReportOptions& options = {});

}  // namespace hocap::qa
