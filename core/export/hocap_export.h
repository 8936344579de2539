#pragma once
// The final annotation in HO-Cap's own v2 layout (hocap-format.md), as a dataset root that
// HO-Cap's toolkit (SequenceLoader) opens: the annotation of a sequence handed on without the
// processed/ intermediates.
//   <out>/<subject>/<date>/meta.yaml, poses_o.npy, poses_m.npy, poses_pv.npy (if any)
//   <out>/<subject>/<date>/<serial>/label_XXXXXX.npz          every label file, each checked
//   <out>/calibration/intrinsics/<serial>.yaml, extrinsics/<file>.yaml, mano/<subject>.yaml
//   <out>/models/<object_id>/...                              the sequence's objects
// A v2 sequence's files are copied byte for byte; a v1 one's meta and calibration are
// rewritten in v2. Colour and depth images are left where they are unless `images` is set.
// The MANO model files are the user's licensed copy and are never copied.
#include <filesystem>

#include "export/export_input.h"

namespace hocap::exporting {

struct HocapExportOptions {
  bool images = false;  // also copy colour/depth images of every camera
  int threads = 1;      // overlaps the copies' flushes; the files do not depend on it
};

// Throws io::FormatError naming the file when a root poses file is missing or malformed, and
// std::invalid_argument when `out` would put the copy onto the sequence itself.
ExportSummary exportHocap(const ExportInput& in, const std::filesystem::path& out, const ExportProgress& progress = {},
                          const HocapExportOptions& options = {});

}  // namespace hocap::exporting
