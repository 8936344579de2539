#pragma once
// Rigid transforms and rotations in the conventions of the whole project: poses are named
// target_from_source (world_from_cam * cam_from_object reads right to left); HO-Cap files and
// Eigen's coeffs() store quaternions xyzw, Eigen's constructor takes w first.
#include <Eigen/Geometry>
#include <span>

namespace hocap::geometry {

// [qx,qy,qz,qw, tx,ty,tz] (HO-Cap's 7-vector) <-> Isometry3d.
Eigen::Isometry3d fromXyzwT(std::span<const double, 7> v);
void toXyzwT(const Eigen::Isometry3d& pose, std::span<double, 7> out);

// Rotation by an axis-angle vector (direction = axis, norm = angle in radians), as MANO uses.
Eigen::Matrix3d rotationFromAxisAngle(const Eigen::Vector3d& axisAngle);
Eigen::Vector3d axisAngleFromRotation(const Eigen::Matrix3d& r);

// Angle of the relative rotation, radians in [0, pi].
double rotationAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

// Interpolation between two poses: slerp on rotation, linear on translation; t in [0, 1].
Eigen::Isometry3d interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double t);

// A world_from_cam for an OpenCV camera (x right, y down, z forward) at `eye` looking at
// `target`, with `up` the world's up direction (the HO-Cap world is Z-up).
Eigen::Isometry3d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                         const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

}  // namespace hocap::geometry
