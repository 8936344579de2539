// OpenCV's surface_matching and PCL's kd-tree meet only in this translation unit.
#include "objects/scan_registration.h"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <utility>
#include <opencv2/surface_matching.hpp>

#include "geometry/depth_points.h"
#include "objects/icp_baseline.h"

namespace hocap::objects {
namespace {

cv::Mat pointsWithNormals(const io::TriangleMesh& mesh) {
  const auto normals = unitVertexNormals(mesh);
  cv::Mat m(static_cast<int>(mesh.vertices.size()), 6, CV_32F);
  for (int i = 0; i < m.rows; ++i) {
    const auto& v = mesh.vertices[static_cast<std::size_t>(i)];
    const auto& n = normals[static_cast<std::size_t>(i)];
    float* row = m.ptr<float>(i);
    row[0] = v.x(), row[1] = v.y(), row[2] = v.z(), row[3] = n.x(), row[4] = n.y(), row[5] = n.z();
  }
  return m;
}

}  // namespace

std::vector<Eigen::Vector3f> unitVertexNormals(const io::TriangleMesh& mesh) {
  std::vector<Eigen::Vector3f> out(mesh.vertices.size(), Eigen::Vector3f::Zero());
  if (mesh.normals.size() == mesh.vertices.size()) {
    out = mesh.normals;
  } else {
    for (const auto& f : mesh.faces) {
      const auto& a = mesh.vertices[static_cast<std::size_t>(f[0])];
      const Eigen::Vector3f n = (mesh.vertices[static_cast<std::size_t>(f[1])] - a).cross(mesh.vertices[static_cast<std::size_t>(f[2])] - a);
      for (int k = 0; k < 3; ++k) out[static_cast<std::size_t>(f[k])] += n;  // |n| = twice the area
    }
  }
  for (auto& n : out) n = n.norm() > 0 ? Eigen::Vector3f(n.normalized()) : Eigen::Vector3f::UnitZ();
  return out;
}

double surfaceInlierFraction(const io::TriangleMesh& model, const Eigen::Isometry3d& worldFromObject,
                             const std::vector<Eigen::Vector3f>& scenePoints, double distance) {
  if (scenePoints.empty() || model.vertices.empty()) return 0;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : scenePoints) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  std::vector<int> index(1);
  std::vector<float> d2(1);
  int inliers = 0;
  for (const auto& v : model.vertices) {
    const Eigen::Vector3f w = (worldFromObject * v.cast<double>()).cast<float>();
    if (tree.nearestKSearch(pcl::PointXYZ(w.x(), w.y(), w.z()), 1, index, d2) == 1 && d2[0] <= distance * distance) ++inliers;
  }
  return static_cast<double>(inliers) / static_cast<double>(model.vertices.size());
}

std::vector<Eigen::Vector3f> cropToModelBox(const std::vector<Eigen::Vector3f>& scenePoints, const io::TriangleMesh& model,
                                            const Eigen::Isometry3d& worldFromObject, double scale) {
  Eigen::AlignedBox3d box;
  for (const auto& v : model.vertices) box.extend(v.cast<double>());
  const Eigen::Vector3d centre = box.center(), half = 0.5 * scale * box.sizes();
  const Eigen::Isometry3d objectFromWorld = worldFromObject.inverse();
  std::vector<Eigen::Vector3f> out;
  for (const auto& p : scenePoints) {
    const Eigen::Vector3d local = objectFromWorld * p.cast<double>() - centre;
    if ((local.array().abs() <= half.array()).all()) out.push_back(p);
  }
  return out;
}

ScanRegistration registerToScan(const io::TriangleMesh& model, const io::TriangleMesh& scene, const ScanRegistrationParams& params) {
  ScanRegistration best;
  if (model.vertices.size() < 10 || scene.vertices.size() < 10) return best;
  cv::ppf_match_3d::PPF3DDetector detector(params.sampling_step, params.distance_step);
  detector.trainModel(pointsWithNormals(model));
  std::vector<cv::ppf_match_3d::Pose3DPtr> poses;
  detector.match(pointsWithNormals(scene), poses, params.scene_fraction, params.distance_step);
  best.candidates = static_cast<int>(poses.size());

  io::TriangleMesh unitModel = model;  // point-to-plane ICP wants unit normals
  unitModel.normals = unitVertexNormals(model);
  // Screen every candidate with a short ICP on a coarse copy of the scan, then refine the few
  // best at full tolerance: most candidates are wrong, and a wrong one never converges, so
  // it would spend every iteration of a full ICP.
  const double coarse = 4 * params.inlier_m;
  const auto sparse = geometry::voxelDownsample(scene.vertices, coarse);
  std::vector<std::pair<double, Eigen::Isometry3d>> screened;
  for (const auto& pose : poses) {
    Eigen::Isometry3d start = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) start.matrix()(r, c) = pose->pose(r, c);
    // ICP sees only the scan near this candidate: the rest is other objects and the floor.
    const auto near = cropToModelBox(sparse, model, start, 1.5);
    if (near.size() < 10) continue;
    const auto icp = pointToPlaneIcp(near, unitModel, start, params.icp_iterations / 3, 2 * coarse);
    screened.emplace_back(surfaceInlierFraction(model, icp.world_from_object, near, coarse), icp.world_from_object);
  }
  std::sort(screened.begin(), screened.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  if (screened.size() > 3) screened.resize(3);
  const auto fine = geometry::voxelDownsample(scene.vertices, params.inlier_m);
  for (const auto& [score, start] : screened) {
    const auto icp = pointToPlaneIcp(cropToModelBox(fine, model, start, 1.5), unitModel, start, params.icp_iterations, 2.5 * params.inlier_m);
    const double fraction = surfaceInlierFraction(model, icp.world_from_object,
                                                  cropToModelBox(scene.vertices, model, icp.world_from_object, 1.5), params.inlier_m);
    if (fraction > best.inlier_fraction) {
      best.found = true;
      best.inlier_fraction = fraction;
      best.world_from_object = icp.world_from_object;
    }
  }
  return best;
}

}  // namespace hocap::objects
