#pragma once
// A sequence opened for review: the recording and everything the pipeline made of it that the
// views draw (object and hand poses, meshes, HoloLens poses, masks, 2D landmarks), read once
// when the sequence opens. Nothing in it changes afterwards, so the prefetch threads read it
// concurrently without locks. It never throws for bad content: what is broken goes into
// problems() and the rest still opens (a missing view shows as broken, the others play).
#include <Eigen/Geometry>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "io/problem.h"
#include "io/sequence.h"
#include "pipeline/annotation_scene.h"
#include "pipeline/hand_landmarks.h"

namespace hocap::review {

class ReviewData {
 public:
  // nullptr only when the folder is not a sequence at all (no readable meta): see problems.
  static std::shared_ptr<const ReviewData> open(const std::filesystem::path& folder, const std::filesystem::path& manoDir,
                                                io::Problems& problems);

  const io::Sequence& sequence() const { return seq_; }
  int numFrames() const { return seq_.numFrames(); }
  // Views: the RealSense cameras in meta order, then the HoloLens (when the meta has one).
  int numViews() const { return static_cast<int>(views_.size()); }
  const io::Camera& camera(int view) const { return views_[static_cast<std::size_t>(view)]; }
  bool isHoloLens(int view) const { return seq_.hololens && view == static_cast<int>(seq_.realsense.size()); }
  // The camera pose at a frame: fixed for RealSense; the HoloLens' from poses_pv (the released
  // file, else the refined one, else the raw one). Nothing when unknown.
  std::optional<Eigen::Isometry3d> worldFromCam(int view, int frame) const;

  const pipeline::AnnotationPoses& poses() const { return poses_; }
  const pipeline::SceneMeshes* meshes() const { return meshes_ ? &*meshes_ : nullptr; }
  const pipeline::HandLandmarks* landmarks() const { return landmarks_ ? &*landmarks_ : nullptr; }
  // Where object masks are read from when a frame has no label file (sam2/ else studio/).
  const std::filesystem::path& maskDir() const { return maskDir_; }
  const io::Problems& problems() const { return problems_; }

 private:
  io::Sequence seq_;
  std::vector<io::Camera> views_;
  std::vector<Eigen::Isometry3d> pv_;
  pipeline::AnnotationPoses poses_;
  std::optional<pipeline::SceneMeshes> meshes_;
  std::optional<pipeline::HandLandmarks> landmarks_;
  std::filesystem::path maskDir_;
  io::Problems problems_;
};

}  // namespace hocap::review
