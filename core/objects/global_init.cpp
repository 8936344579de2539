#include "objects/global_init.h"

#include <algorithm>
#include <cmath>

#include "objects/sdf_tracker.h"

namespace hocap::objects {
namespace {

constexpr double kClamp = 0.02;  // a point farther than this costs the same: outliers stay bounded

double score(const std::vector<Eigen::Vector3f>& pts, const sdf::SdfGrid& grid, const Eigen::Isometry3d& worldFromObject) {
  const Eigen::Isometry3d objectFromWorld = worldFromObject.inverse();
  double sum = 0;
  for (const auto& p : pts) {
    const double d = std::min(std::abs(grid.sample(objectFromWorld * p.cast<double>())), kClamp);
    sum += d * d;
  }
  return sum / static_cast<double>(std::max<std::size_t>(1, pts.size()));
}

}  // namespace

GlobalInitResult globalInitialise(const std::vector<Eigen::Vector3f>& points, const sdf::SdfGrid& grid, int directions, int turns) {
  GlobalInitResult result;
  if (points.size() < 50) {
    result.reason = "only " + std::to_string(points.size()) + " points of the object";
    return result;
  }
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : points) centroid += p.cast<double>();
  centroid /= static_cast<double>(points.size());
  // The grid's centre is the object frame's bounding-box centre; the cloud's centroid sits
  // near it when several views see the object from around.
  const Eigen::Vector3d gridCentre = grid.origin + 0.5 * grid.voxel * (grid.dims.cast<double>() - Eigen::Vector3d::Ones());
  std::vector<Eigen::Vector3f> sample;
  for (std::size_t i = 0; i < points.size(); i += std::max<std::size_t>(1, points.size() / 400)) sample.push_back(points[i]);
  struct Candidate {
    double cost;
    Eigen::Isometry3d pose;
  };
  std::vector<Candidate> candidates;
  const double golden = M_PI * (3 - std::sqrt(5.0));
  for (int d = 0; d < directions; ++d) {
    const double z = 1 - 2 * (d + 0.5) / directions, r = std::sqrt(1 - z * z);
    const Eigen::Vector3d axis(r * std::cos(golden * d), r * std::sin(golden * d), z);
    const Eigen::Quaterniond tilt = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis);
    for (int k = 0; k < turns; ++k) {
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.linear() = (tilt * Eigen::AngleAxisd(2 * M_PI * k / turns, Eigen::Vector3d::UnitZ())).toRotationMatrix();
      pose.translation() = centroid - pose.linear() * gridCentre;
      candidates.push_back({score(sample, grid, pose), pose});
    }
  }
  std::partial_sort(candidates.begin(), candidates.begin() + std::min<std::ptrdiff_t>(6, static_cast<std::ptrdiff_t>(candidates.size())),
                    candidates.end(), [](const Candidate& a, const Candidate& b) { return a.cost < b.cost; });
  TrackerParams params;
  params.bands_m = {0.05, 0.02, 0.01};
  params.prior_weight = 0;
  params.smoothness = 0;
  const SdfTracker tracker(grid, params);
  double best = 1e9;
  for (std::size_t c = 0; c < std::min<std::size_t>(6, candidates.size()); ++c) {
    const auto r = tracker.track(points, candidates[c].pose, std::nullopt);
    if (!r.ok) continue;
    const double cost = score(sample, grid, r.world_from_object);
    if (cost < best) {
      best = cost;
      result.ok = true;
      result.world_from_object = r.world_from_object;
      result.rms_sdf_m = r.rms_sdf_m;
    }
  }
  if (!result.ok) result.reason = "no rotation hypothesis converged";
  return result;
}

}  // namespace hocap::objects
