#include "capture/pose_interpolation.h"

#include <algorithm>

#include "capture/stream_sync.h"

namespace hocap::capture {

PoseInterpolator::PoseInterpolator(std::vector<TimedPose> poses) : poses_(std::move(poses)) {
  std::vector<std::int64_t> stamps;
  for (auto& p : poses_) {
    p.q.normalize();
    stamps.push_back(p.stamp_ns);
  }
  const std::int64_t period = medianPeriod(stamps);
  reach_ns_ = period / 2;
  max_gap_ns_ = std::max<std::int64_t>(4 * period, 100'000'000);
}

std::optional<TimedPose> PoseInterpolator::at(std::int64_t t) const {
  if (poses_.empty()) return std::nullopt;
  const auto after = std::lower_bound(poses_.begin(), poses_.end(), t,
                                      [](const TimedPose& p, std::int64_t v) { return p.stamp_ns < v; });
  if (after == poses_.begin()) {
    if (after->stamp_ns - t > reach_ns_) return std::nullopt;
    return TimedPose{t, after->q, after->t};
  }
  const auto before = std::prev(after);
  if (after == poses_.end()) {
    if (t - before->stamp_ns > reach_ns_) return std::nullopt;
    return TimedPose{t, before->q, before->t};
  }
  const std::int64_t span = after->stamp_ns - before->stamp_ns;
  if (span > max_gap_ns_) return std::nullopt;
  const double a = span > 0 ? static_cast<double>(t - before->stamp_ns) / static_cast<double>(span) : 0.0;
  // Eigen's slerp takes the shorter arc, so q and -q (the same rotation) interpolate alike.
  return TimedPose{t, before->q.slerp(a, after->q).normalized(), (1 - a) * before->t + a * after->t};
}

}  // namespace hocap::capture
