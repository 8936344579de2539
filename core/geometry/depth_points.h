#pragma once
// Depth images to 3D points: one view, or all views fused in the world frame (masked, cropped
// to the table's work volume, voxel-downsampled). The fused cloud is what object initialisation
// and SDF refinement fit meshes to (the paper's multi-view point cloud).
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <vector>

#include "geometry/pinhole_camera.h"

namespace hocap::geometry {

struct AlignedBox {
  Eigen::Vector3d min, max;
  bool contains(const Eigen::Vector3d& p) const { return (p.array() >= min.array()).all() && (p.array() <= max.array()).all(); }
};

// HO-Cap's table work volume in world metres (the toolkit's crop limits).
AlignedBox hocapWorkVolume();

struct DepthView {
  const cv::Mat* depth_mm = nullptr;  // CV_16UC1, 0 = invalid
  const cv::Mat* mask = nullptr;      // CV_8UC1, optional
  int mask_value = -1;                // -1: any non-zero mask pixel; else that value only
  PinholeCamera camera;
};

// Points of one view, in the world frame (or the camera frame with inWorld = false).
std::vector<Eigen::Vector3f> depthToPoints(const DepthView& view, int stride = 1, bool inWorld = true);

// All views in the world frame, cropped to `crop` when given, then downsampled to one point
// per voxel of `voxel` metres (PCL's voxel grid; 0 keeps every point).
std::vector<Eigen::Vector3f> fuseViews(std::span<const DepthView> views, double voxel,
                                       const std::optional<AlignedBox>& crop = hocapWorkVolume());

std::vector<Eigen::Vector3f> voxelDownsample(const std::vector<Eigen::Vector3f>& points, double voxel);

}  // namespace hocap::geometry
