#pragma once
// The annotation as a YOLO detection dataset (the Ultralytics layout): images/<serial>_XXXXXX.jpg,
// labels/<serial>_XXXXXX.txt with one "class cx cy w h" line per visible instance (box of its
// seg_mask pixels, normalised by the image size, so every value is in [0, 1]), and data.yaml
// naming the classes: 0..K-1 the sequence's objects in meta order (seg_mask 1..K), then
// right_hand, left_hand. An image with nothing visible gets an empty label file (a negative).
#include <filesystem>

#include "export/export_input.h"

namespace hocap::exporting {

// `threads` only overlaps the work (file copies and flushes): the files do not depend on it.
ExportSummary exportYolo(const ExportInput& in, const std::filesystem::path& out, const ExportProgress& progress = {}, int threads = 1);

}  // namespace hocap::exporting
