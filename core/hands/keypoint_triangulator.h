#pragma once
// KeypointTriangulator: one 3D point from its 2D detections in several calibrated views, per
// joint (the paper's 3D keypoints step). The reference needs >= 5 views with all 21 joints,
// DLT per view pair and 500 Adam steps per candidate; here every pair gives a closed-form
// candidate (midpoint of the two rays' closest points), candidates are scored by how many
// views reproject within `inlier_px` (ties: lower error), the best is refined by Gauss-Newton
// on its inliers' reprojection error, and the inlier set is re-collected and refined once
// more. Two good views suffice; a joint from a view whose hand sides were swapped is an
// outlier of the others and drops out like any other.
#include <Eigen/Core>
#include <span>
#include <vector>

#include "geometry/pinhole_camera.h"

namespace hocap::hands {

struct TriangulatorParams {
  double inlier_px = 14.0;  // the reference's threshold
  int min_views = 2;        // inliers needed for a point
  int refine_iterations = 5;
};

struct Observation {
  int view = -1;          // index into the triangulator's cameras
  Eigen::Vector2d pixel;  // detected (u, v)
};

struct TriangulatedPoint {
  bool ok = false;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // world metres
  std::vector<int> views;   // inlier views, ascending
  double rms_px = 0;        // reprojection RMS over the inliers
  // In [0, 1]: the share of the given views that agree, times a factor falling with the
  // inliers' RMS error relative to inlier_px (1 at 0 px, 0.5 at inlier_px / 2).
  double confidence = 0;
};

class KeypointTriangulator {
 public:
  KeypointTriangulator(std::vector<geometry::PinholeCamera> cameras, TriangulatorParams params = {});

  // Observations with a view index outside the camera list, or a non-finite pixel, are
  // ignored; fewer than min_views agreeing views give ok = false.
  TriangulatedPoint triangulate(std::span<const Observation> observations) const;

  const std::vector<geometry::PinholeCamera>& cameras() const { return cameras_; }
  const TriangulatorParams& params() const { return params_; }

 private:
  std::vector<geometry::PinholeCamera> cameras_;
  std::vector<Eigen::Matrix<double, 3, 4>> projections_;
  std::vector<Eigen::Matrix3d> inverseK_;
  TriangulatorParams params_;
};

}  // namespace hocap::hands
