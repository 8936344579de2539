#pragma once
// What the images say about a recording's annotation, gathered in one pass over every RealSense
// view and frame (each depth image and label file is read once): how far the observed depth
// lies from the rendered surface of each object and hand, how far each label file's 2D joints
// lie from its own 3D joints projected with its own K, and how well its masks cover the
// rendered silhouettes. The scene is rendered at half resolution: the signs are medians and
// overlaps over hundreds of pixels, which lose nothing by it, and the pass is four times faster.
#include <array>
#include <atomic>
#include <map>
#include <string>
#include <vector>

#include "io/problem.h"
#include "pipeline/annotation_scene.h"
#include "qa/stretches.h"

namespace hocap::qa {

struct ViewEvidence {
  // track -> per frame: median |observed - rendered depth| (mm) over the track's pixels in all
  // views, where the observed surface is not in front of it (an occluder the scene lacks).
  std::map<std::string, Series> depth_mm;
  // [view][side 0 right, 1 left] -> per frame: mean distance (px) of the label's 2D joints from
  // its 3D joints projected with its cam_K.
  std::vector<std::array<Series, 2>> joints_px;
  // [view] track -> per frame: 1 - IoU of the label's mask and the rendered silhouette.
  std::vector<std::map<std::string, Series>> mask_miss;
  std::vector<io::Problem> unreadable;  // label or depth files that could not be read
};

struct ViewEvidenceOptions {
  double scale = 0.5;            // of the rendered image against the camera's
  double occluder_m = 0.02;      // observed this much in front of the render: something else is there
  double cap_m = 0.05;           // a pixel's residual counts at most this much (silhouette edges)
  int min_pixels = 20;           // fewer of a track's pixels in a frame: no value
  int threads = 1;
  const std::atomic<bool>* cancel = nullptr;
};

// `scene` may be null (meshes or MANO unreadable): then only the label joints are checked.
ViewEvidence gatherViewEvidence(const io::Sequence& seq, const pipeline::AnnotationPoses& poses, const pipeline::SceneMeshes* scene,
                                const ViewEvidenceOptions& options = {});

}  // namespace hocap::qa
