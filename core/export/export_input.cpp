#include "export/export_input.h"

#include "io/annotation_files.h"
#include "io/format_error.h"

namespace hocap::exporting {

namespace fs = std::filesystem;

ExportInput prepareExport(const io::Sequence& seq) {
  ExportInput in;
  in.sequence = &seq;
  std::size_t missing = 0;
  fs::path firstMissing;
  for (std::size_t c = 0; c < seq.realsense.size(); ++c) {
    const auto& cam = seq.realsense[c];
    if (!cam.world_from_cam) {
      // The labels stage draws no labels for it either; released labels would still be usable
      // in image space, but BOP and the video need the pose, so it is left out everywhere.
      in.warnings.push_back(cam.serial + ": no extrinsics for this camera, left out");
      continue;
    }
    for (int f = 0; f < seq.numFrames(); ++f) {
      const auto label = seq.labelPath(cam.serial, f);
      if (!fs::exists(label)) {
        if (missing++ == 0) firstMissing = label;
        continue;
      }
      in.images.push_back({static_cast<int>(c), f, seq.colorPath(cam.serial, f), seq.depthPath(cam.serial, f), label});
    }
  }
  const std::string runLabels = "run `hocap run " + seq.folder.string() + " --stages labels` first";
  if (in.images.empty())
    throw io::FormatError(firstMissing.empty() ? seq.folder : firstMissing, "no label files in the sequence (label_XXXXXX.npz per RealSense view): " + runLabels);
  if (missing > 0)
    in.warnings.push_back(std::to_string(missing) + " label files missing, their images left out (first: " + firstMissing.string() + "); " + runLabels);

  const auto& first = in.images.front();
  const auto label = io::readLabelFrame(first.label, in.camera(first).height, in.camera(first).width);
  if (label.obj_class_inds.size() != seq.objects.size())
    throw io::FormatError(first.label, "holds " + std::to_string(label.obj_class_inds.size()) + " objects, meta.yaml lists " +
                                           std::to_string(seq.objects.size()));
  in.class_inds = label.obj_class_inds;
  in.class_names = label.obj_class_names;
  return in;
}

void requireColorImages(const ExportInput& in) {
  for (const auto& im : in.images)
    if (fs::exists(im.color)) return;
  throw io::FormatError(in.images.front().color, "no colour image of any labelled view exists (" + std::to_string(in.images.size()) +
                                                     " labelled images): nothing to export");
}

}  // namespace hocap::exporting
