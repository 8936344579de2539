#pragma once
// A finding's frame as a reviewer wants to see it first: the view that shows its track best (or
// the view it names), the colour image with what is judged drawn over it (the annotation
// rendered, or for a label finding the label file itself), cropped around it.
#include <opencv2/core.hpp>
#include <string>

#include "pipeline/annotation_scene.h"
#include "qa/finding.h"

namespace hocap::qa {

struct Thumbnail {
  cv::Mat image;  // CV_8UC3; empty if the recording has no view to draw
  std::string serial;
  int frame = 0;
};

// `scene` may be null (meshes unreadable): then only label files are drawn.
Thumbnail findingThumbnail(const io::Sequence& seq, const pipeline::AnnotationPoses& poses, const pipeline::SceneMeshes* scene, const Finding& finding);

}  // namespace hocap::qa
