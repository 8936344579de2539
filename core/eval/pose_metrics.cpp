#include "eval/pose_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hocap::eval {

double addError(const std::vector<Eigen::Vector3d>& modelPoints, const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth) {
  if (modelPoints.empty()) return 0.0;
  double sum = 0.0;
  for (const auto& p : modelPoints) sum += (estimate * p - truth * p).norm();
  return sum / static_cast<double>(modelPoints.size());
}

double addsError(const std::vector<Eigen::Vector3d>& modelPoints, const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth) {
  if (modelPoints.empty()) return 0.0;
  std::vector<Eigen::Vector3d> truthPoints;
  truthPoints.reserve(modelPoints.size());
  for (const auto& p : modelPoints) truthPoints.push_back(truth * p);
  double sum = 0.0;
  for (const auto& p : modelPoints) {
    const Eigen::Vector3d e = estimate * p;
    double best = std::numeric_limits<double>::max();
    for (const auto& q : truthPoints) best = std::min(best, (e - q).squaredNorm());
    sum += std::sqrt(best);
  }
  return sum / static_cast<double>(modelPoints.size());
}

std::vector<Eigen::Vector3d> modelSubsample(const std::vector<Eigen::Vector3f>& vertices, std::size_t maxPoints) {
  std::vector<Eigen::Vector3d> out;
  if (vertices.empty() || maxPoints == 0) return out;
  const std::size_t stride = (vertices.size() + maxPoints - 1) / maxPoints;
  for (std::size_t i = 0; i < vertices.size(); i += stride) out.push_back(vertices[i].cast<double>());
  return out;
}

double accuracyAuc(const std::vector<double>& errors, double maxThreshold) {
  if (errors.empty() || maxThreshold <= 0) return 0.0;
  // Each error e contributes (maxThreshold - e) of the thresholds at which it counts as correct.
  double area = 0.0;
  for (const double e : errors)
    if (std::isfinite(e) && e < maxThreshold) area += maxThreshold - std::max(e, 0.0);
  return 100.0 * area / (maxThreshold * static_cast<double>(errors.size()));
}

double rotationErrorDeg(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth, const objects::Symmetry& s) {
  return objects::symmetricAngle(estimate.linear(), truth.linear(), s) * 180.0 / M_PI;
}

double translationError(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth) {
  return (estimate.translation() - truth.translation()).norm();
}

}  // namespace hocap::eval
