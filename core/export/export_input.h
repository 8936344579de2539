#pragma once
// What every export walks over: the RealSense images of a sequence that have a label file
// (the labels stage's output, or a HO-Cap download's released labels), and the object classes
// those labels name. Checked once here, so that each format starts from the same list and a
// sequence without labels fails before anything is written.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "io/sequence.h"

namespace hocap::exporting {

struct LabelledImage {
  int camera = 0;  // index into Sequence::realsense
  int frame = 0;
  std::filesystem::path color;  // may be missing: each format says what it does then
  std::filesystem::path depth;
  std::filesystem::path label;
};

struct ExportInput {
  const io::Sequence* sequence = nullptr;
  std::vector<LabelledImage> images;  // camera-major, frames ascending
  // Per sequence object (meta object_ids order), from the first label file: obj_class_inds
  // index hocap-objects.tsv's rows, objects not in it follow it.
  std::vector<std::int64_t> class_inds;
  std::vector<std::string> class_names;
  std::vector<std::string> warnings;  // missing label files, cameras without extrinsics

  const io::Camera& camera(const LabelledImage& im) const { return sequence->realsense[static_cast<std::size_t>(im.camera)]; }
};

// Throws io::FormatError naming the file when no label file exists at all (with the command
// that writes them) or when the first one is unreadable. Missing label files of some frames or
// views are left out and listed in `warnings` (other commands carry on past missing frames).
ExportInput prepareExport(const io::Sequence& seq);

// For the image datasets (COCO, YOLO): throws io::FormatError naming the first colour image
// when none of the labelled images has one (an annotation copied without its images).
void requireColorImages(const ExportInput& in);

// Reports (done, total, what) from the exporters; the CLI prints it on stderr.
using ExportProgress = std::function<void(int done, int total, const std::string& what)>;

// What one format wrote, for the command's one-line summary and its --json.
struct ExportSummary {
  std::string format;
  std::filesystem::path out;
  int images = 0;     // images (or video frames) written
  int instances = 0;  // object and hand annotations written
  int files = 0;      // files written
  std::vector<std::string> warnings;
  std::string detail;  // the format's own words for the summary line
};

}  // namespace hocap::exporting
