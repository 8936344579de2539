#include "review/scene_builder.h"

#include <cmath>
#include <exception>
#include <opencv2/imgcodecs.hpp>
#include <unordered_set>

#include "export/overlay.h"
#include "io/format_error.h"
#include "io/image_io.h"

namespace fs = std::filesystem;

namespace hocap::review {

CloudSampling cloudSampling(CloudDetail detail) {
  return detail == CloudDetail::Coarse ? CloudSampling{4, 0.01} : CloudSampling{2, 0.004};
}

namespace {

std::array<std::uint8_t, 3> rgbOfLabel(int value) {
  const cv::Scalar c = exporting::labelColor(value);  // BGR
  return {static_cast<std::uint8_t>(c[2]), static_cast<std::uint8_t>(c[1]), static_cast<std::uint8_t>(c[0])};
}

// A voxel's integer cell as one 64-bit key (21 bits a side: +-10 km at 1 cm).
std::uint64_t voxelKey(const Eigen::Vector3f& p, float inv) {
  auto cell = [inv](float x) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(x * inv)) + (1 << 20)) & 0x1FFFFF; };
  return cell(p.x()) | (cell(p.y()) << 21) | (cell(p.z()) << 42);
}

}  // namespace

SceneSetup buildSceneSetup(const ReviewData& data, io::Problems* problems) {
  SceneSetup s;
  for (int v = 0; v < data.numViews(); ++v) {
    const auto& cam = data.camera(v);
    SceneCamera c;
    c.serial = cam.serial;
    c.hololens = data.isHoloLens(v);
    c.width = cam.width;
    c.height = cam.height;
    c.K = cam.K;
    std::optional<Eigen::Isometry3d> pose = data.worldFromCam(v, 0);
    for (int f = 1; !pose && c.hololens && f < data.numFrames(); ++f) pose = data.worldFromCam(v, f);
    if (pose) c.world_from_cam = *pose;
    c.posed = pose.has_value();
    s.cameras.push_back(c);
  }
  const auto& seq = data.sequence();
  for (std::size_t k = 0; k < seq.objects.size(); ++k) {
    SceneObject o;
    o.id = seq.objects[k].id;
    o.name = seq.objects[k].name;
    o.rgb = rgbOfLabel(static_cast<int>(k) + 1);
    // The textured mesh shows what the object looks like; the cleaned one is the fallback.
    for (const auto& path : {seq.objects[k].textured_mesh, seq.objects[k].cleaned_mesh}) {
      if (path.empty() || !fs::exists(path)) continue;
      try {
        o.mesh = io::loadMesh(path);
        break;
      } catch (const std::exception& e) {
        if (problems) problems->push_back({path.string(), e.what(), -1});
      }
    }
    s.objects.push_back(std::move(o));
  }
  if (const auto* m = data.meshes())
    for (int side = 0; side < 2; ++side) s.hand_faces[static_cast<std::size_t>(side)] = m->handFaces(side);
  s.hand_rgb = {rgbOfLabel(5), rgbOfLabel(6)};
  return s;
}

SceneFrame buildSceneFrame(const ReviewData& data, int frame, CloudDetail detail) {
  SceneFrame out;
  out.frame = frame;
  const auto& seq = data.sequence();
  const auto sampling = cloudSampling(detail);
  const auto box = geometry::hocapWorkVolume();
  const float inv = static_cast<float>(1.0 / sampling.voxel);
  std::unordered_set<std::uint64_t> taken;
  for (std::size_t v = 0; v < seq.realsense.size(); ++v) {
    const auto& cam = seq.realsense[v];
    if (!cam.world_from_cam) continue;
    cv::Mat depth, color;
    const cv::Size cameraSize(cam.width, cam.height);
    try {
      depth = io::readDepthImage(seq.depthPath(cam.serial, frame), cameraSize);
    } catch (const std::exception&) {
      continue;
    }
    // The colour at half size is enough for points taken every 2nd pixel or sparser; a broken
    // colour image leaves the points grey (the grid names the file).
    try {
      color = io::readImageFile(seq.colorPath(cam.serial, frame), cv::IMREAD_REDUCED_COLOR_2, cameraSize);
    } catch (const io::FormatError&) {
      color.release();
    }
    const Eigen::Matrix3f R = cam.world_from_cam->linear().cast<float>();
    const Eigen::Vector3f t = cam.world_from_cam->translation().cast<float>();
    const float fx = static_cast<float>(cam.K(0, 0)), fy = static_cast<float>(cam.K(1, 1));
    const float cx = static_cast<float>(cam.K(0, 2)), cy = static_cast<float>(cam.K(1, 2));
    for (int y = 0; y < depth.rows; y += sampling.stride) {
      const auto* row = depth.ptr<std::uint16_t>(y);
      for (int x = 0; x < depth.cols; x += sampling.stride) {
        if (row[x] == 0) continue;
        const float z = row[x] * 0.001f;
        const Eigen::Vector3f p = R * Eigen::Vector3f((static_cast<float>(x) - cx) / fx * z, (static_cast<float>(y) - cy) / fy * z, z) + t;
        if (!box.contains(p.cast<double>())) continue;
        if (!taken.insert(voxelKey(p, inv)).second) continue;
        out.points.push_back(p);
        std::array<std::uint8_t, 3> rgb{160, 160, 160};
        if (!color.empty()) {
          const auto& c = color.at<cv::Vec3b>(std::min(y / 2, color.rows - 1), std::min(x / 2, color.cols - 1));
          rgb = {c[2], c[1], c[0]};
        }
        out.rgb.push_back(rgb);
      }
    }
  }
  const auto& poses = data.poses();
  for (std::size_t k = 0; k < seq.objects.size(); ++k) {
    std::optional<Eigen::Isometry3d> pose;
    if (k < poses.objects.size() && frame < static_cast<int>(poses.objects[k].size())) pose = poses.objects[k][static_cast<std::size_t>(frame)];
    out.world_from_object.push_back(pose);
  }
  if (const auto* m = data.meshes())
    for (int side = 0; side < 2; ++side)
      if (frame < static_cast<int>(poses.hands[static_cast<std::size_t>(side)].size()))
        out.hand_vertices[static_cast<std::size_t>(side)] = m->handVertices(poses, side, frame);
  if (data.sequence().hololens) out.world_from_hololens = data.worldFromCam(data.numViews() - 1, frame);
  return out;
}

}  // namespace hocap::review
