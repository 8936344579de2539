#pragma once
// Stand-ins for the learned detectors of the reference pipeline (SAM2 masks, FoundationPose
// per-view object poses, MediaPipe 2D landmarks), made from the ground truth with the error
// kinds those detectors show: boundary jitter, dropped frames, pose noise, gross outliers,
// failures when little is visible, joint outliers, left/right swaps, missed hands. A "bad
// stretch" of frames makes them fail badly, for review tests.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <opencv2/core.hpp>

namespace hocap::synth {

struct DetectorModel {
  int mask_jitter_px = 2;              // boundary moved in or out by up to this
  double mask_drop = 0.02;             // an object's mask missing in a view and frame
  double pose_rot_sigma_deg = 3.0;
  double pose_trans_sigma_mm = 5.0;    // across the optical axis
  double pose_depth_sigma_mm = 10.0;   // along it
  double pose_outlier = 0.05;          // random rotation, 3 cm offset
  double pose_outlier_offset_m = 0.03;
  int pose_min_pixels = 300;           // fewer visible pixels: the view fails
  double pose_fail = 0.05;
  double kp_sigma_px = 3.0;
  double kp_outlier = 0.03;            // a joint off by kp_outlier_px
  double kp_outlier_px = 30.0;
  double kp_swap = 0.02;               // left and right exchanged in a view and frame
  double kp_min_visible = 0.4;         // fewer visible joints: the hand is not detected
  double holo_jitter_m = 0.01;
  double holo_jitter_deg = 1.0;
};

// labels: ground-truth seg_mask (1..K objects). Returns a SAM2-layout mask (object index + 1).
cv::Mat simulateSam2Mask(const cv::Mat& labels, int numObjects, const DetectorModel& m, bool bad, std::uint64_t seed);

// cam_from_object with FoundationPose-like errors; nothing when the view fails.
std::optional<Eigen::Isometry3d> simulateObjectPose(const Eigen::Isometry3d& camFromObject, int visiblePixels,
                                                     const DetectorModel& m, bool bad, std::uint64_t seed);

using Keypoints2d = std::array<std::array<Eigen::Vector2d, 21>, 2>;  // 0 right, 1 left
using Visibility = std::array<std::array<bool, 21>, 2>;
// -1 marks a missing joint, as in mp_handmarks_results.npz; `present` says which hands exist.
std::array<std::array<std::array<std::int64_t, 2>, 21>, 2> simulateHandmarks(const Keypoints2d& truth, const Visibility& visible,
                                                                             const std::array<bool, 2>& present, int width, int height,
                                                                             const DetectorModel& m, bool bad, std::uint64_t seed);

Eigen::Isometry3d jitterPose(const Eigen::Isometry3d& worldFromObject, double metres, double degrees, std::uint64_t seed);

}  // namespace hocap::synth
