#include "hands/keypoint_triangulator.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hocap::hands {
namespace {

struct Ray {
  int view;
  Eigen::Vector2d pixel;
  Eigen::Vector3d origin, direction;  // world, unit direction
};

// The midpoint of the shortest segment between two rays, when they are far from parallel and
// it lies in front of both cameras.
bool closestApproach(const Ray& a, const Ray& b, Eigen::Vector3d& out) {
  const Eigen::Vector3d w = a.origin - b.origin;
  const double ab = a.direction.dot(b.direction);
  const double denom = 1 - ab * ab;
  if (denom < 1e-6) return false;  // under ~0.08 deg apart: depth is unobservable
  const double da = a.direction.dot(w), db = b.direction.dot(w);
  const double sa = (ab * db - da) / denom, sb = (db - ab * da) / denom;
  if (sa <= 0 || sb <= 0) return false;
  out = 0.5 * (a.origin + sa * a.direction + b.origin + sb * b.direction);
  return true;
}

}  // namespace

KeypointTriangulator::KeypointTriangulator(std::vector<geometry::PinholeCamera> cameras, TriangulatorParams params)
    : cameras_(std::move(cameras)), params_(params) {
  for (const auto& c : cameras_) {
    projections_.push_back(c.projectionMatrix());
    inverseK_.push_back(c.K.inverse());
  }
}

TriangulatedPoint KeypointTriangulator::triangulate(std::span<const Observation> observations) const {
  TriangulatedPoint result;
  std::vector<Ray> rays;
  rays.reserve(observations.size());
  for (const auto& o : observations) {
    if (o.view < 0 || o.view >= static_cast<int>(cameras_.size()) || !o.pixel.allFinite()) continue;
    const auto& cam = cameras_[static_cast<std::size_t>(o.view)];
    const Eigen::Vector3d d = cam.world_from_cam.linear() * (inverseK_[static_cast<std::size_t>(o.view)] * o.pixel.homogeneous());
    rays.push_back({o.view, o.pixel, cam.world_from_cam.translation(), d.normalized()});
  }
  const int n = static_cast<int>(rays.size());
  if (n < params_.min_views) return result;

  const double limit2 = params_.inlier_px * params_.inlier_px;
  // Squared reprojection error of X in ray i's view; infinite behind the camera.
  auto error2 = [&](const Eigen::Vector3d& X, const Ray& r) {
    const Eigen::Vector3d x = projections_[static_cast<std::size_t>(r.view)] * X.homogeneous();
    if (x.z() <= 1e-6) return std::numeric_limits<double>::infinity();
    return (x.head<2>() / x.z() - r.pixel).squaredNorm();
  };
  auto score = [&](const Eigen::Vector3d& X, int& inliers, double& sum) {
    inliers = 0;
    sum = 0;
    for (const auto& r : rays) {
      const double e = error2(X, r);
      if (e <= limit2) ++inliers, sum += e;
    }
  };

  // Every pair's candidate; the one most views agree with wins (ties: lower error).
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  int bestInliers = 0;
  double bestSum = 0;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      Eigen::Vector3d X;
      if (!closestApproach(rays[static_cast<std::size_t>(i)], rays[static_cast<std::size_t>(j)], X)) continue;
      int inliers;
      double sum;
      score(X, inliers, sum);
      if (inliers > bestInliers || (inliers == bestInliers && inliers > 0 && sum < bestSum)) best = X, bestInliers = inliers, bestSum = sum;
    }
  if (bestInliers < params_.min_views) return result;

  // Gauss-Newton on the inliers' reprojection error (3 unknowns: normal equations by hand).
  std::vector<const Ray*> inlierRays;
  auto collect = [&](const Eigen::Vector3d& X) {
    inlierRays.clear();
    for (const auto& r : rays)
      if (error2(X, r) <= limit2) inlierRays.push_back(&r);
  };
  auto refine = [&](Eigen::Vector3d X) {
    for (int it = 0; it < params_.refine_iterations; ++it) {
      Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
      Eigen::Vector3d g = Eigen::Vector3d::Zero();
      for (const Ray* r : inlierRays) {
        const auto& P = projections_[static_cast<std::size_t>(r->view)];
        const Eigen::Vector3d x = P * X.homogeneous();
        if (x.z() <= 1e-6) continue;
        const double iz = 1 / x.z();
        const Eigen::Vector2d e = x.head<2>() * iz - r->pixel;
        // d(u,v)/dX = (P_rows01 - (u,v) P_row2) / z
        Eigen::Matrix<double, 2, 3> J;
        J.row(0) = (P.block<1, 3>(0, 0) - x.x() * iz * P.block<1, 3>(2, 0)) * iz;
        J.row(1) = (P.block<1, 3>(1, 0) - x.y() * iz * P.block<1, 3>(2, 0)) * iz;
        H += J.transpose() * J;
        g += J.transpose() * e;
      }
      const Eigen::Vector3d step = H.ldlt().solve(-g);
      if (!step.allFinite()) break;
      X += step;
      if (step.squaredNorm() < 1e-14) break;
    }
    return X;
  };
  collect(best);
  Eigen::Vector3d X = refine(best);
  // Refinement can bring in views the pair's candidate just missed (or drop one): once more.
  collect(X);
  if (static_cast<int>(inlierRays.size()) < params_.min_views) return result;
  X = refine(X);
  collect(X);
  if (static_cast<int>(inlierRays.size()) < params_.min_views || !X.allFinite()) return result;

  double sum = 0;
  for (const Ray* r : inlierRays) {
    sum += error2(X, *r);
    result.views.push_back(r->view);
  }
  std::sort(result.views.begin(), result.views.end());
  result.ok = true;
  result.point = X;
  result.rms_px = std::sqrt(sum / static_cast<double>(inlierRays.size()));
  result.confidence = static_cast<double>(inlierRays.size()) / static_cast<double>(n) / (1 + result.rms_px / (0.5 * params_.inlier_px));
  return result;
}

}  // namespace hocap::hands
