#include "qa/finding_thumbnail.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "export/overlay.h"
#include "geometry/rasterizer.h"
#include "hands/mano_model.h"
#include "io/annotation_files.h"
#include "io/image_io.h"

namespace hocap::qa {
namespace fs = std::filesystem;

namespace {

// The seg_mask value of a track: objects 1..K in object_ids order, 5 right, 6 left; 0 for a view.
int labelOf(const io::Sequence& seq, const std::string& track) {
  if (track == "right") return 5;
  if (track == "left") return 6;
  for (std::size_t k = 0; k < seq.objects.size(); ++k)
    if (seq.objects[k].id == track) return static_cast<int>(k) + 1;
  return 0;
}

geometry::PinholeCamera cameraOf(const io::Camera& c) { return {c.K, *c.world_from_cam, c.width, c.height}; }

// The annotation of `frame` in view `c` as a label file would hold it.
io::LabelFrame renderedLabel(const io::Camera& c, const pipeline::AnnotationPoses& poses, const pipeline::SceneMeshes& scene, int frame) {
  geometry::Rasterizer r(cameraOf(c));
  r.clear();
  scene.draw(r, poses, frame);
  io::LabelFrame label;
  label.cam_K = c.K.cast<float>();
  label.seg_mask = r.labels().clone();
  for (int s = 0; s < 2; ++s) {
    const auto& p = poses.hands[static_cast<std::size_t>(s)][static_cast<std::size_t>(frame)];
    if (!p || !scene.mano(s)) continue;
    const auto posed = hands::forward(*scene.mano(s), *p, poses.betas);
    for (int j = 0; j < io::kNumHandJoints; ++j)
      if (const auto uv = r.camera().projectWorld(Eigen::Vector3d(posed.joints21.row(j).transpose()));
          uv && uv->x() >= 0 && uv->y() >= 0 && uv->x() < c.width && uv->y() < c.height)
        label.hand_joints_2d[static_cast<std::size_t>(s)][static_cast<std::size_t>(j)] << std::llround(uv->x()), std::llround(uv->y());
  }
  return label;
}

// The view whose quarter-size render shows the track's label most (the first view if none).
std::size_t bestView(const io::Sequence& seq, const pipeline::AnnotationPoses& poses, const pipeline::SceneMeshes& scene, int frame, int label) {
  std::size_t best = 0;
  int most = -1;
  for (std::size_t v = 0; v < seq.realsense.size(); ++v) {
    const auto& c = seq.realsense[v];
    if (!c.world_from_cam) continue;
    geometry::Rasterizer r(geometry::scaledCamera(cameraOf(c), 0.25, *c.world_from_cam));
    r.clear();
    scene.draw(r, poses, frame);
    const int n = label > 0 ? cv::countNonZero(r.labels() == label) : cv::countNonZero(r.labels());
    if (n > most) most = n, best = v;
  }
  return best;
}

}  // namespace

Thumbnail findingThumbnail(const io::Sequence& seq, const pipeline::AnnotationPoses& poses, const pipeline::SceneMeshes* scene, const Finding& f) {
  Thumbnail t;
  if (seq.realsense.empty()) return t;
  const int n = std::max(1, seq.numFrames());
  t.frame = std::clamp((f.frames.begin + std::max(f.frames.begin, f.frames.end - 1)) / 2, 0, n - 1);
  std::size_t v = 0;
  if (const auto it = std::find_if(seq.realsense.begin(), seq.realsense.end(), [&](const io::Camera& c) { return c.serial == f.serial; });
      it != seq.realsense.end())
    v = static_cast<std::size_t>(it - seq.realsense.begin());
  else if (scene)
    v = bestView(seq, poses, *scene, t.frame, labelOf(seq, f.track));
  const auto& c = seq.realsense[v];
  t.serial = c.serial;
  io::LabelFrame label;
  bool have = false;
  if (f.kind == kind::kLabel2d) {
    try {
      label = io::readLabelFrame(seq.labelPath(c.serial, t.frame), c.height, c.width);
      have = true;
    } catch (const std::exception&) {
      // Drawn from the annotation below instead.
    }
  }
  if (!have && scene && c.world_from_cam) {
    label = renderedLabel(c, poses, *scene, t.frame);
    have = true;
  }
  cv::Mat bgr;
  try {
    if (const auto file = seq.colorPath(c.serial, t.frame); fs::exists(file)) bgr = io::readColorImage(file);
  } catch (const std::exception&) {
    // An unreadable image still shows the annotation, on grey.
  }
  if (bgr.empty()) bgr = cv::Mat(c.height, c.width, CV_8UC3, cv::Scalar(40, 40, 40));
  if (!have) {
    t.image = bgr;
    return t;
  }
  const int track = labelOf(seq, f.track);
  const cv::Mat focus = track > 0 && cv::countNonZero(label.seg_mask == track) > 0 ? cv::Mat(label.seg_mask == track) : label.seg_mask;
  t.image = exporting::cropAroundLabels(exporting::drawLabelOverlay(bgr, label), focus);
  return t;
}

}  // namespace hocap::qa
