#include "geometry/depth_points.h"

namespace hocap::geometry {

AlignedBox hocapWorkVolume() { return {{-0.60, -0.35, -0.01}, {0.60, 0.35, 0.80}}; }

std::vector<Eigen::Vector3f> depthToPoints(const DepthView& view, int stride, bool inWorld) {
  const cv::Mat& depth = *view.depth_mm;
  std::vector<Eigen::Vector3f> out;
  out.reserve(static_cast<std::size_t>(depth.total() / static_cast<std::size_t>(stride * stride) / 2));
  const Eigen::Isometry3d& worldFromCam = view.camera.world_from_cam;
  for (int v = 0; v < depth.rows; v += stride) {
    const auto* d = depth.ptr<std::uint16_t>(v);
    const auto* m = view.mask ? view.mask->ptr<std::uint8_t>(v) : nullptr;
    for (int u = 0; u < depth.cols; u += stride) {
      if (d[u] == 0) continue;
      if (m && (view.mask_value < 0 ? m[u] == 0 : m[u] != view.mask_value)) continue;
      const Eigen::Vector3d p = view.camera.unprojectCam(u, v, d[u] * 1e-3);
      out.push_back((inWorld ? worldFromCam * p : p).cast<float>());
    }
  }
  return out;
}

std::vector<Eigen::Vector3f> fuseViews(std::span<const DepthView> views, double voxel, const std::optional<AlignedBox>& crop) {
  std::vector<Eigen::Vector3f> all;
  for (const auto& view : views) {
    const auto points = depthToPoints(view);
    if (!crop) {
      all.insert(all.end(), points.begin(), points.end());
      continue;
    }
    for (const auto& p : points)
      if (crop->contains(p.cast<double>())) all.push_back(p);
  }
  return voxel > 0 ? voxelDownsample(all, voxel) : all;
}

}  // namespace hocap::geometry
