#include "pipeline/visible_surface.h"

#include <algorithm>
#include <cmath>

namespace hocap::pipeline {

SurfaceSamples surfaceSamples(const io::TriangleMesh& mesh, int count) {
  SurfaceSamples s;
  if (mesh.vertices.empty() || count <= 0) return s;
  // The file's normals, or the faces' (area-weighted) where it has none.
  std::vector<Eigen::Vector3d> normals(mesh.vertices.size(), Eigen::Vector3d::Zero());
  if (mesh.normals.size() == mesh.vertices.size()) {
    for (std::size_t i = 0; i < normals.size(); ++i) normals[i] = mesh.normals[i].cast<double>();
  } else {
    for (const auto& f : mesh.faces) {
      const Eigen::Vector3d a = mesh.vertices[static_cast<std::size_t>(f[0])].cast<double>(), b = mesh.vertices[static_cast<std::size_t>(f[1])].cast<double>(),
                            c = mesh.vertices[static_cast<std::size_t>(f[2])].cast<double>();
      const Eigen::Vector3d n = (b - a).cross(c - a);
      for (int k = 0; k < 3; ++k) normals[static_cast<std::size_t>(f[k])] += n;
    }
  }
  const std::size_t step = std::max<std::size_t>(1, mesh.vertices.size() / static_cast<std::size_t>(count));
  for (std::size_t i = 0; i < mesh.vertices.size(); i += step) {
    const Eigen::Vector3d n = normals[i].norm() > 0 ? Eigen::Vector3d(normals[i].normalized()) : Eigen::Vector3d::Zero();
    if (!(n.norm() > 0.5)) continue;  // a vertex without a usable normal says nothing about facing
    s.points.push_back(mesh.vertices[i].cast<double>());
    s.normals.push_back(n.normalized());
  }
  return s;
}

double seenThroughShare(const io::Sequence& seq, const FrameImages& images, const SurfaceSamples& samples,
                        const Eigen::Isometry3d& worldFromObject, double margin) {
  int checked = 0, seenThrough = 0;
  for (std::size_t v = 0; v < seq.realsense.size() && v < images.depth.size(); ++v) {
    const auto& cam = seq.realsense[v];
    const cv::Mat& depth = images.depth[v];
    if (depth.empty() || !cam.world_from_cam || depth.type() != CV_16UC1) continue;
    const Eigen::Isometry3d camFromObject = cam.world_from_cam->inverse() * worldFromObject;
    for (std::size_t i = 0; i < samples.points.size(); ++i) {
      const Eigen::Vector3d p = camFromObject * samples.points[i];
      if (p.z() < 0.1) continue;
      // Facing the camera: the normal points back along the ray.
      if ((camFromObject.linear() * samples.normals[i]).dot(p) >= 0) continue;
      const Eigen::Vector3d uv = cam.K * (p / p.z());
      const int u = static_cast<int>(std::lround(uv.x())), r = static_cast<int>(std::lround(uv.y()));
      if (u < 0 || r < 0 || u >= depth.cols || r >= depth.rows) continue;
      const auto measured = depth.at<std::uint16_t>(r, u);
      if (measured == 0) continue;
      ++checked;
      if (measured * 0.001 > p.z() + margin) ++seenThrough;
    }
  }
  return checked == 0 ? 0.0 : static_cast<double>(seenThrough) / checked;
}

}  // namespace hocap::pipeline
