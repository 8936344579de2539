#pragma once
// FoundationPose's per-frame pose files of the HO-Cap scripts: np.savetxt of 7 values, one per
// line (qx qy qz qw tx ty tz, object to camera, metres); a failed view is seven -1. The fused
// ob_in_world files hold 8 values, the last a valid flag.
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>

namespace hocap::io {

struct PoseText {
  std::optional<Eigen::Isometry3d> pose;  // nothing: the view failed (all -1)
  bool valid_flag = true;                 // the 8th value, when present
};

// Throws FormatError naming the file: missing, not 7 (or 8) numbers, NaN, or a zero quaternion.
PoseText readPoseText(const std::filesystem::path& path);
std::string formatPoseText(const std::optional<Eigen::Isometry3d>& pose, std::optional<bool> validFlag = std::nullopt);

}  // namespace hocap::io
