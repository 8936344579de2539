#pragma once
// The annotation as one COCO dataset (cocodataset.org "data format"), for 2D detectors,
// instance segmentation and hand keypoint models: annotations.json over all RealSense images,
// the images copied to images/<serial>/XXXXXX.jpg (file_name is relative to the export folder).
// Categories: each object (id = obj_class_inds + 1, the BOP obj_id; name from the label) and
// right_hand / left_hand (hocap-objects.tsv rows RIGHT_HAND, LEFT_HAND + 1) with the 21
// keypoints and skeleton. Each instance with visible pixels in seg_mask becomes an annotation:
// segmentation as compressed COCO RLE ({"size": [h, w], "counts": "<string>"}, as pycocotools'
// mask.encode gives it), area = its pixel count, bbox = its tight box [x, y, w, h] (inside the
// image), iscrowd 0; hands also keypoints [x, y, v] * 21 (v 2: seg_mask shows that hand at the
// joint, 1: annotated but covered, 0: not annotated) and num_keypoints.
#include <filesystem>

#include "export/export_input.h"

namespace hocap::exporting {

// `threads` only overlaps the work (file copies and flushes): the files do not depend on it.
ExportSummary exportCoco(const ExportInput& in, const std::filesystem::path& out, const ExportProgress& progress = {}, int threads = 1);

}  // namespace hocap::exporting
