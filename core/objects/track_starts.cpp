#include "objects/track_starts.h"

#include <algorithm>
#include <cmath>

#include "objects/global_init.h"

namespace hocap::objects {

const char* trackStartName(TrackStart s) {
  switch (s) {
    case TrackStart::Predicted: return "predicted";
    case TrackStart::Previous: return "previous";
    case TrackStart::Initial: return "object-init";
    case TrackStart::Neighbours: return "neighbours";
    case TrackStart::Search: return "search";
  }
  return "?";
}

Eigen::Isometry3d predictConstantVelocity(const Eigen::Isometry3d& beforePrevious, const Eigen::Isometry3d& previous) {
  // The world-frame motion of the last frame, applied once more.
  Eigen::Isometry3d step = previous * beforePrevious.inverse();
  const Eigen::Quaterniond q(step.linear());
  step.linear() = q.normalized().toRotationMatrix();
  return step * previous;
}

std::optional<Eigen::Isometry3d> smoothnessReference(const FrameStarts& s) {
  if (s.previous && s.before_previous) return predictConstantVelocity(*s.before_previous, *s.previous);
  return s.previous;
}

TrackedFrame trackFromStarts(const SdfTracker& tracker, const sdf::SdfGrid& grid, const std::vector<Eigen::Vector3f>& cloud,
                             const FrameStarts& s) {
  const auto reference = smoothnessReference(s);
  std::vector<std::pair<TrackStart, Eigen::Isometry3d>> starts;
  if (s.previous && s.before_previous) starts.emplace_back(TrackStart::Predicted, *reference);
  if (s.previous) starts.emplace_back(TrackStart::Previous, *s.previous);
  if (s.initial) starts.emplace_back(TrackStart::Initial, *s.initial);
  TrackedFrame best;
  best.result.reason = "no start: neither an initial pose nor a previous frame";
  auto consider = [&](TrackStart code, const Eigen::Isometry3d& start) {
    TrackResult r = tracker.track(cloud, start, reference, s.initial);
    if (!r.ok) {
      if (!best.result.ok) best.result.reason = r.reason;
      return;
    }
    // Starts in order of preference: a later one must fit better, not as well (the same
    // minimum reached from two starts differs in the last digits only).
    if (!best.result.ok || r.score < best.result.score * (1 - 1e-6)) best = {r, code};
  };
  for (const auto& [code, start] : starts) consider(code, start);
  if (cloud.empty()) return best;
  std::vector<double> recent = s.recent_scores;
  if (recent.size() >= 3) {
    std::nth_element(recent.begin(), recent.begin() + static_cast<std::ptrdiff_t>(recent.size() / 2), recent.end());
    const double median = recent[recent.size() / 2];
    const bool jumped = !best.result.ok || (best.result.score > s.jump_factor * median && best.result.rms_sdf_m > 0.002);
    if (jumped) {
      const auto g = globalInitialise(cloud, grid);
      if (g.ok) consider(TrackStart::Search, g.world_from_object);
    }
  }
  return best;
}

PoseGap poseGap(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, const Symmetry& symmetry) {
  return {symmetricAngle(a.linear(), b.linear(), symmetry) * 180 / M_PI, (a.translation() - b.translation()).norm()};
}

}  // namespace hocap::objects
