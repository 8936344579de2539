#include "pipeline/object_cloud.h"

#include <opencv2/imgproc.hpp>

#include "geometry/depth_points.h"
#include "io/format_error.h"
#include "io/image_io.h"

namespace hocap::pipeline {

FrameImages readFrameImages(const io::Sequence& seq, const std::filesystem::path& masks, int f, std::vector<FrameFailure>& failures) {
  FrameImages out;
  out.depth.resize(seq.realsense.size());
  out.mask.resize(seq.realsense.size());
  for (std::size_t v = 0; v < seq.realsense.size(); ++v) {
    const auto& cam = seq.realsense[v];
    try {
      out.depth[v] = io::readDepthImage(seq.depthPath(cam.serial, f));
      const auto mp = masks / cam.serial / "mask" / ("mask_" + io::frameId(f) + ".png");
      if (std::filesystem::exists(mp)) out.mask[v] = io::readMaskImage(mp);
    } catch (const io::FormatError& e) {
      failures.push_back({f, "", e.what()});
    }
  }
  return out;
}

std::vector<Eigen::Vector3f> objectCloud(const io::Sequence& seq, const FrameImages& images, int k, double voxel) {
  std::vector<cv::Mat> objectMasks(seq.realsense.size());
  std::vector<geometry::DepthView> views;
  for (std::size_t v = 0; v < seq.realsense.size(); ++v) {
    const auto& cam = seq.realsense[v];
    if (images.depth[v].empty() || images.mask[v].empty() || !cam.world_from_cam) continue;
    // Eroded by 2 px: mask borders (SAM2's are off by a pixel or two) mix the object's depth
    // with the hand's and the table's.
    const cv::Mat m = images.mask[v] == k + 1;
    cv::erode(m, objectMasks[v], cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
    views.push_back({&images.depth[v], &objectMasks[v], 255, {cam.K, *cam.world_from_cam, cam.width, cam.height}});
  }
  return geometry::fuseViews(views, voxel);
}

std::vector<Eigen::Vector3f> nonObjectCloud(const io::Sequence& seq, const FrameImages& images, double voxel,
                                            const std::optional<geometry::AlignedBox>& near) {
  std::vector<cv::Mat> keep(seq.realsense.size());
  std::vector<geometry::DepthView> views;
  for (std::size_t v = 0; v < seq.realsense.size(); ++v) {
    const auto& cam = seq.realsense[v];
    if (images.depth[v].empty() || !cam.world_from_cam) continue;
    if (images.mask[v].empty()) {
      keep[v] = cv::Mat(images.depth[v].size(), CV_8UC1, cv::Scalar(255));
    } else {
      // Objects grown by 2 px: their borders carry the object's depth into the hand's points.
      cv::Mat objects;
      cv::dilate(images.mask[v] > 0, objects, cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
      keep[v] = objects == 0;
    }
    views.push_back({&images.depth[v], &keep[v], 255, {cam.K, *cam.world_from_cam, cam.width, cam.height}});
  }
  return geometry::fuseViews(views, voxel, near ? near : geometry::hocapWorkVolume());
}

void growBox(std::optional<geometry::AlignedBox>& box, const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& points, double margin) {
  if (points.rows() == 0) return;
  const Eigen::Vector3d lo = points.colwise().minCoeff().transpose().array() - margin, hi = points.colwise().maxCoeff().transpose().array() + margin;
  if (!box) box = geometry::AlignedBox{lo, hi};
  else box = geometry::AlignedBox{box->min.cwiseMin(lo), box->max.cwiseMax(hi)};
}

}  // namespace hocap::pipeline
