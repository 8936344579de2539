#include "qa/pose_jitter.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "geometry/se3.h"
#include "qa/stretches.h"

namespace hocap::qa {
std::vector<Finding> poseJitter(const std::string& track, const std::vector<std::optional<Eigen::Isometry3d>>& poses, const JitterParams& p) {
  const int n = static_cast<int>(poses.size());
  const auto at = [&](int f) -> const std::optional<Eigen::Isometry3d>& { return poses[static_cast<std::size_t>(f)]; };
  // Second differences: of translation (mm) and of the body-frame rotation steps (deg).
  std::vector<std::optional<Eigen::Vector3d>> accelMm(poses.size()), accelDeg(poses.size());
  for (int f = 1; f + 1 < n; ++f) {
    if (!at(f - 1) || !at(f) || !at(f + 1)) continue;
    const auto &a = *at(f - 1), &b = *at(f), &c = *at(f + 1);
    accelMm[static_cast<std::size_t>(f)] = (c.translation() - 2 * b.translation() + a.translation()) * 1000;
    const Eigen::Vector3d before = geometry::axisAngleFromRotation(a.linear().transpose() * b.linear());
    const Eigen::Vector3d after = geometry::axisAngleFromRotation(b.linear().transpose() * c.linear());
    accelDeg[static_cast<std::size_t>(f)] = (after - before) * 180 / M_PI;
  }
  // Jitter turns back: a pose off the path pulls its neighbours' second differences the other
  // way (+e, -2e, +e). Starting or stopping, however hard, does not. What counts at frame f is
  // the smaller of its neighbours' accelerations against its own.
  const auto backAndForth = [&](const std::vector<std::optional<Eigen::Vector3d>>& acc) {
    std::vector<std::optional<double>> out(acc.size());
    for (std::size_t f = 1; f + 1 < acc.size(); ++f) {
      if (!acc[f - 1] || !acc[f] || !acc[f + 1]) continue;
      const double len = acc[f]->norm();
      if (len <= 0) {
        out[f] = 0.0;
        continue;
      }
      const Eigen::Vector3d dir = *acc[f] / len;
      out[f] = std::min({len, std::max(0.0, -acc[f - 1]->dot(dir)), std::max(0.0, -acc[f + 1]->dot(dir))});
    }
    return out;
  };
  const auto oscMm = backAndForth(accelMm), oscDeg = backAndForth(accelDeg);
  const auto [mMm, sMm] = robustSpread(oscMm);
  const auto [mDeg, sDeg] = robustSpread(oscDeg);
  std::vector<double> score(poses.size(), 0.0);
  std::vector<bool> flagged(poses.size(), false);
  for (std::size_t f = 0; f < poses.size(); ++f) {
    if (!oscMm[f]) continue;
    const double zMm = (*oscMm[f] - mMm) / std::max(sMm, p.floor_mm), zDeg = (*oscDeg[f] - mDeg) / std::max(sDeg, p.floor_deg);
    score[f] = std::max(zMm, zDeg);
    flagged[f] = score[f] >= p.min_score && (*oscMm[f] >= p.min_translation_mm || *oscDeg[f] >= p.min_rotation_deg);
  }
  std::vector<Finding> out;
  for (const auto& run : flaggedStretches(flagged, p.merge_gap)) {
    double worst = 0, worstMm = 0, worstDeg = 0;
    for (int g = run.begin; g < run.end; ++g) {
      const auto i = static_cast<std::size_t>(g);
      worst = std::max(worst, score[i]);
      if (oscMm[i]) worstMm = std::max(worstMm, *oscMm[i]), worstDeg = std::max(worstDeg, *oscDeg[i]);
    }
    std::ostringstream d;
    d.precision(3);
    d << "poses going back and forth by up to " << worstMm << " mm and " << worstDeg << " deg per frame^2 (this track's median " << mMm << " mm, "
      << mDeg << " deg)";
    // The frames whose poses make it: the second differences at f - 1 .. f + 1 read f - 2 .. f + 2.
    out.push_back({kind::kJitter, track, "", {std::max(0, run.begin - 2), std::min(n, run.end + 2)}, worst, d.str()});
  }
  return out;
}

}  // namespace hocap::qa
