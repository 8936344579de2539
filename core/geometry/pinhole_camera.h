#pragma once
// The camera model of HO-Cap: pinhole K without distortion (the toolkit applies none), a pose
// world_from_cam, and an image size. Projection: pixel = K * cam_from_world * X.
#include <Eigen/Geometry>
#include <optional>

namespace hocap::geometry {

struct PinholeCamera {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::Isometry3d world_from_cam = Eigen::Isometry3d::Identity();
  int width = 0;
  int height = 0;

  Eigen::Isometry3d camFromWorld() const { return world_from_cam.inverse(); }
  Eigen::Vector3d center() const { return world_from_cam.translation(); }
  Eigen::Vector3d viewDirection() const { return world_from_cam.linear().col(2); }

  // Pixel (u, v) and depth z (m along the optical axis) of a camera-frame point.
  Eigen::Vector3d projectCam(const Eigen::Vector3d& pointCam) const;
  // Of a world point; nothing if it lies behind the camera (z <= near).
  std::optional<Eigen::Vector3d> projectWorld(const Eigen::Vector3d& pointWorld, double near = 1e-4) const;
  // The point at depth z (m) behind pixel (u, v), in the camera / world frame.
  Eigen::Vector3d unprojectCam(double u, double v, double z) const;
  Eigen::Vector3d unprojectWorld(double u, double v, double z) const;
  // Inside the image and between near and far (m).
  bool inFrustum(const Eigen::Vector3d& pointWorld, double near = 0.1, double far = 10.0) const;
  // The 3x4 projection matrix P = K [R | t] of cam_from_world.
  Eigen::Matrix<double, 3, 4> projectionMatrix() const;
};

// The camera of an image resampled by `s` (at least 8 px a side), posed at `worldFromCam`: K
// scaled so that pixel centres stay pixel centres, u' = (u + 0.5) s - 0.5.
PinholeCamera scaledCamera(const PinholeCamera& camera, double s, const Eigen::Isometry3d& worldFromCam);


}  // namespace hocap::geometry
