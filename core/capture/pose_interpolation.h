#pragma once
// Head poses sampled at their own rate, read off at the HoloLens PV image times: rotation by
// slerp, translation linearly, between the two poses around each time.
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <vector>

namespace hocap::capture {

struct TimedPose {
  std::int64_t stamp_ns = 0;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // normalised on the way in
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

class PoseInterpolator {
 public:
  // Stamps non-decreasing (the caller checks and names the topic). Gaps longer than
  // max(4 periods, 100 ms) are not bridged: a pose there would be invented, not measured.
  explicit PoseInterpolator(std::vector<TimedPose> poses);
  // Outside the stream by more than half a period, or inside a gap: none.
  std::optional<TimedPose> at(std::int64_t stamp_ns) const;
  std::int64_t maxGapNs() const { return max_gap_ns_; }

 private:
  std::vector<TimedPose> poses_;
  std::int64_t reach_ns_ = 0;
  std::int64_t max_gap_ns_ = 0;
};

}  // namespace hocap::capture
