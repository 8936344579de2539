#pragma once
// The fused point cloud of one object in one frame: the depth of every RealSense view masked
// by the object's segmentation (SAM2 layout), in the world frame, voxel-downsampled. Shared by
// object-init (the built-in initialisation) and object-track.
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <opencv2/core.hpp>
#include <vector>

#include "geometry/depth_points.h"
#include "io/sequence.h"
#include "pipeline/stage.h"

namespace hocap::pipeline {

struct FrameImages {
  std::vector<cv::Mat> depth;  // per RealSense view; empty where unreadable
  std::vector<cv::Mat> mask;   // per view; empty where missing
};

// Reads one frame's depth and masks; unreadable files are reported in `failures`.
FrameImages readFrameImages(const io::Sequence& seq, const std::filesystem::path& masks, int frame, std::vector<FrameFailure>& failures);

inline constexpr double kObjectCloudVoxel = 0.003;  // about 1-6k points per hand-held object
// object-track's own: the voxel's centroid is one point whatever it averages, so 3 mm voxels
// weigh a sparse noisy voxel as much as a dense one; at 1.5 mm the cloud keeps almost every
// pixel's depth (measured: the bunny of the synthetic world 0.18 -> 0.13 deg median error).
inline constexpr double kObjectTrackVoxel = 0.0015;

std::vector<Eigen::Vector3f> objectCloud(const io::Sequence& seq, const FrameImages& images, int objectIndex,
                                         double voxel = kObjectCloudVoxel);

// The fused cloud of everything no object mask claims (hands, arms, table), 3 mm voxels as
// the reference's hand points: the hand fit isolates its hand's points from it by distance to
// the posed MANO surface.
inline constexpr double kHandCloudVoxel = 0.003;
// `near`: only points inside this box (the hands' boxes grown by the isolation radius): the rest
// of the cloud is the table and the room, most of the points and none of the hand's.
std::vector<Eigen::Vector3f> nonObjectCloud(const io::Sequence& seq, const FrameImages& images, double voxel = kHandCloudVoxel,
                                            const std::optional<geometry::AlignedBox>& near = std::nullopt);

// Grows `box` (or starts it) to hold every row of `points` plus `margin` on each side.
void growBox(std::optional<geometry::AlignedBox>& box, const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& points, double margin);

}  // namespace hocap::pipeline
