#include "geometry/pinhole_camera.h"

#include <algorithm>
#include <cmath>

namespace hocap::geometry {

Eigen::Vector3d PinholeCamera::projectCam(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d h = K * p;
  return {h.x() / h.z(), h.y() / h.z(), p.z()};
}

std::optional<Eigen::Vector3d> PinholeCamera::projectWorld(const Eigen::Vector3d& pointWorld, double near) const {
  const Eigen::Vector3d p = camFromWorld() * pointWorld;
  if (p.z() <= near) return std::nullopt;
  return projectCam(p);
}

Eigen::Vector3d PinholeCamera::unprojectCam(double u, double v, double z) const {
  // K^-1 of a pinhole without skew, written out: no matrix inverse per pixel.
  const double fx = K(0, 0), fy = K(1, 1), cx = K(0, 2), cy = K(1, 2), s = K(0, 1);
  const double y = (v - cy) / fy;
  const double x = (u - cx - s * y) / fx;
  return {x * z, y * z, z};
}

Eigen::Vector3d PinholeCamera::unprojectWorld(double u, double v, double z) const {
  return world_from_cam * unprojectCam(u, v, z);
}

bool PinholeCamera::inFrustum(const Eigen::Vector3d& pointWorld, double near, double far) const {
  const auto p = projectWorld(pointWorld, near);
  return p && p->z() <= far && p->x() >= 0 && p->y() >= 0 && p->x() < width && p->y() < height;
}

Eigen::Matrix<double, 3, 4> PinholeCamera::projectionMatrix() const {
  const Eigen::Isometry3d cw = camFromWorld();
  Eigen::Matrix<double, 3, 4> rt;
  rt.leftCols<3>() = cw.linear();
  rt.col(3) = cw.translation();
  return K * rt;
}

PinholeCamera scaledCamera(const PinholeCamera& camera, double s, const Eigen::Isometry3d& worldFromCam) {
  PinholeCamera cam;
  cam.width = std::max(8, static_cast<int>(std::lround(camera.width * s)));
  cam.height = std::max(8, static_cast<int>(std::lround(camera.height * s)));
  cam.K = camera.K;
  cam.K.row(0) *= s;
  cam.K.row(1) *= s;
  cam.K(0, 2) += 0.5 * s - 0.5;
  cam.K(1, 2) += 0.5 * s - 0.5;
  cam.world_from_cam = worldFromCam;
  return cam;
}

}  // namespace hocap::geometry
