#pragma once
// The PoseEstimator seam: one object's pose in one view of one frame (FoundationPose's job in
// the paper). The per-view estimates are fused across views by objects::fusePoses in the
// object-init stage. Two sources plug in here:
//   - ObInCamImporter: the files a FoundationPose run left, <object>/ob_in_cam/<serial>/<frame>.txt
//     (object to camera as 7 values qx qy qz qw tx ty tz, io/pose_text.h; the reference scripts'
//     layout, also written by `hocap synth`);
//   - WorkerPoseEstimator: a lab's own estimator behind the external-worker protocol.
// Without either, object-init uses its built-in global search and SDF tracking instead (it works
// on the fused cloud of all views, not per view, so it is not a PoseEstimator).
#include <Eigen/Geometry>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "detect/external_worker.h"

namespace hocap::detect {

struct PoseQuery {
  std::string object_id;
  std::string serial;
  int frame = 0;
  std::filesystem::path image, depth;  // colour JPEG, depth PNG (mm)
  std::filesystem::path label_mask;    // the frame's label PNG of this view (value = object index + 1)
  int label_value = 0;                 // this object's value in it
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  std::filesystem::path mesh;
};

struct PoseEstimate {
  std::optional<Eigen::Isometry3d> cam_from_object;  // none: no estimate for this view
  std::string error;                                 // why, when it was a failure (empty: simply none)
};

class PoseEstimator {
 public:
  virtual ~PoseEstimator() = default;
  virtual std::string name() const = 0;
  virtual PoseEstimate estimate(const PoseQuery& query) = 0;
};

// Reads <dir>/<serial>/<frame 6 digits>.txt; a missing file is no estimate, an unreadable one
// an error naming it.
class ObInCamImporter final : public PoseEstimator {
 public:
  explicit ObInCamImporter(std::filesystem::path obInCamDir) : dir_(std::move(obInCamDir)) {}
  std::string name() const override { return "ob_in_cam import (" + dir_.string() + ")"; }
  PoseEstimate estimate(const PoseQuery& query) override;

 private:
  std::filesystem::path dir_;
};

// Asks an external worker ("estimate_pose"); the object's binary mask is written to `scratch`
// for it. The request also carries "object_id", "serial" and "frame", so that a worker can keep
// a tracking state per object and camera (FoundationPose registers on the first frame and
// tracks after). Worker failures come back as per-query errors; it never throws for them.
class WorkerPoseEstimator final : public PoseEstimator {
 public:
  // Throws std::invalid_argument when the worker's command cannot be found.
  WorkerPoseEstimator(WorkerConfig config, std::filesystem::path scratch);
  std::string name() const override;
  PoseEstimate estimate(const PoseQuery& query) override;

 private:
  ExternalWorker worker_;
  std::filesystem::path scratch_;
};

}  // namespace hocap::detect
