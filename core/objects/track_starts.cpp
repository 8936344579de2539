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
  if (cloud.empty()) {
    best.result.reason = "no points of the object in any view";
    return best;
  }
  best.result.reason = "no start: neither an initial pose nor a previous frame";
  const double cap = tracker.params().bands_m.empty() ? 0.01 : tracker.params().bands_m.back();
  auto consider = [&](TrackStart code, const Eigen::Isometry3d& start) {
    TrackResult r = tracker.track(cloud, start, reference, s.initial);
    if (!r.ok) {
      if (!best.result.ok) best.result.reason = r.reason;
      return;
    }
    const double seen = s.seen_through ? s.seen_through(r.world_from_object) : 0.0;
    const double judged = r.score + seen * cap * cap;
    // Starts in order of preference: a later one must fit better, not as well (the same
    // minimum reached from two starts differs in the last digits only).
    if (!best.result.ok || judged < best.judged * (1 - 1e-6)) best = {r, code, seen, judged};
  };
  for (const auto& [code, start] : starts) consider(code, start);
  if (cloud.empty()) return best;
  // Nothing to start from (an object coming back into view that object-init did not see):
  // the search is the only start.
  if (starts.empty()) {
    if (cloud.size() < s.min_search_points) {
      best.result.reason = "no initial pose, and " + std::to_string(cloud.size()) + " points are too few to search on";
      return best;
    }
    const auto g = globalInitialise(cloud, grid);
    if (g.ok) consider(TrackStart::Search, g.world_from_object);
    else best.result.reason = "no initial pose, and the search found none: " + g.reason;
    return best;
  }
  std::vector<double> recent = s.recent_scores;
  if (recent.size() >= 3) {
    std::nth_element(recent.begin(), recent.begin() + static_cast<std::ptrdiff_t>(recent.size() / 2), recent.end());
    const double median = recent[recent.size() / 2];
    const bool jumped = !best.result.ok || (best.judged > s.jump_factor * median && best.result.rms_sdf_m > 0.002);
    if (jumped && cloud.size() >= s.min_search_points) {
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
