#include "eval/labelling_targets.h"

#include <algorithm>
#include <cmath>

#include "eval/annotation_sets.h"
#include "eval/object_keypoints.h"
#include "export/overlay.h"
#include "geometry/pinhole_camera.h"
#include "geometry/rasterizer.h"
#include "io/format_error.h"
#include "io/image_io.h"
#include "objects/object_registry.h"
#include "pipeline/annotation_scene.h"

namespace hocap::eval {
namespace fs = std::filesystem;

std::vector<LabelTarget> labellingTargets(const io::Sequence& seq, const std::vector<std::vector<Eigen::Vector3d>>& objectKeypoints) {
  std::vector<LabelTarget> out;
  for (std::size_t k = 0; k < seq.objects.size() && k < objectKeypoints.size(); ++k)
    for (std::size_t i = 0; i < objectKeypoints[k].size(); ++i) {
      LabelTarget t;
      t.id = objectTarget(seq.objects[k].id, static_cast<int>(i));
      t.name = seq.objects[k].id + " keypoint " + std::to_string(i + 1);
      t.object = static_cast<int>(k);
      t.keypoint = static_cast<int>(i);
      out.push_back(std::move(t));
    }
  for (int s = 0; s < 2; ++s)
    for (int j = 0; j < 21; ++j) {
      LabelTarget t;
      t.id = handTarget(s, j);
      t.name = std::string(s == 0 ? "right " : "left ") + exporting::kHandJointNames[static_cast<std::size_t>(j)];
      t.side = s;
      t.joint = j;
      out.push_back(std::move(t));
    }
  return out;
}

cv::Mat keypointThumbnail(const io::TriangleMesh& mesh, const Eigen::Vector3d& keypoint, int size) {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& v : mesh.vertices) centre += v.cast<double>();
  if (!mesh.vertices.empty()) centre /= static_cast<double>(mesh.vertices.size());
  double radius = 1e-3;
  for (const auto& v : mesh.vertices) radius = std::max(radius, (v.cast<double>() - centre).norm());
  // Seen from the keypoint's side, so that it faces the camera.
  Eigen::Vector3d toward = keypoint - centre;
  if (toward.norm() < 1e-9) toward = Eigen::Vector3d::UnitZ();
  toward.normalize();
  const Eigen::Vector3d z = -toward;
  const Eigen::Vector3d up = std::abs(z.y()) < 0.9 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d x = up.cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  const double f = size * 1.1;
  const double distance = 1.15 * radius * (2.0 * f / size);  // the bounding sphere just inside the picture
  geometry::PinholeCamera cam;
  cam.K << f, 0, (size - 1) / 2.0, 0, f, (size - 1) / 2.0, 0, 0, 1;
  cam.world_from_cam.linear() << x, y, z;
  cam.world_from_cam.translation() = centre - z * distance;
  cam.width = size;
  cam.height = size;

  // Lambert shading towards the camera; the rasteriser has no lights of its own.
  std::vector<Eigen::Vector3f> normals(mesh.vertices.size(), Eigen::Vector3f::Zero());
  for (const auto& t : mesh.faces) {
    const auto& a = mesh.vertices[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3f n = (mesh.vertices[static_cast<std::size_t>(t[1])] - a).cross(mesh.vertices[static_cast<std::size_t>(t[2])] - a);
    for (int i = 0; i < 3; ++i) normals[static_cast<std::size_t>(t[i])] += n;
  }
  std::vector<Eigen::Vector3f> colors(mesh.vertices.size());
  for (std::size_t i = 0; i < colors.size(); ++i) {
    const Eigen::Vector3d n = normals[i].cast<double>().normalized();
    const double lit = 0.25 + 0.75 * std::abs(n.dot(z));
    colors[i] = Eigen::Vector3f(200, 190, 180) * static_cast<float>(lit);
  }
  geometry::Rasterizer r(cam, 1e-4);
  r.clear(cv::Vec3b(48, 40, 36));
  geometry::RenderMesh m;
  m.vertices = &mesh.vertices;
  m.faces = &mesh.faces;
  m.colors = &colors;
  r.draw(m);
  cv::Mat out = r.color().clone();
  if (const auto p = cam.projectWorld(keypoint)) {
    const int u = static_cast<int>(std::lround(p->x())), v = static_cast<int>(std::lround(p->y()));
    const int ring = std::max(3, size / 10);
    for (int dy = -ring - 1; dy <= ring + 1; ++dy)
      for (int dx = -ring - 1; dx <= ring + 1; ++dx) {
        const double d = std::hypot(dx, dy);
        const int px = u + dx, py = v + dy;
        if (px < 0 || py < 0 || px >= size || py >= size) continue;
        if (std::abs(d - ring) < 1.0) out.at<cv::Vec3b>(py, px) = cv::Vec3b(40, 40, 255);
        else if (d < 1.5) out.at<cv::Vec3b>(py, px) = cv::Vec3b(40, 40, 255);
      }
  }
  return out;
}

struct LabellingSource::Recording {
  io::Sequence seq;
  std::unique_ptr<pipeline::SceneMeshes> scene;
  std::vector<std::vector<Eigen::Vector3d>> keypoints;
  std::vector<LabelTarget> targets;
  AnnotationSet annotation;
  std::vector<cv::Mat> thumbnails;  // per target, made once
};

LabellingSource::LabellingSource(fs::path registry, fs::path manoDir, int minVisiblePx)
    : registry_(std::move(registry)), manoDir_(std::move(manoDir)), minVisiblePx_(minVisiblePx) {}
LabellingSource::~LabellingSource() = default;

LabellingSource::Recording& LabellingSource::recording(const std::string& folder) {
  if (const auto it = recordings_.find(folder); it != recordings_.end()) return *it->second;
  if (const auto it = failed_.find(folder); it != failed_.end()) throw io::FormatError(folder, it->second);
  auto load = io::loadSequence(folder);
  if (!load.sequence) {
    // Said once per recording, not re-read for each of its images.
    failed_[folder] = load.problems.empty() ? "not a recording" : load.problems.front().message;
    throw io::FormatError(folder, failed_[folder]);
  }
  auto rec = std::make_unique<Recording>();
  rec->seq = std::move(*load.sequence);
  std::vector<std::string> skipped;  // a recording without MANO files still labels its objects
  rec->scene = std::make_unique<pipeline::SceneMeshes>(rec->seq, manoDir_, &skipped);
  std::vector<std::string> ids;
  for (const auto& obj : rec->seq.objects) ids.push_back(obj.id);
  const auto records = objects::registeredRecords(ids, registry_);
  for (int k = 0; k < static_cast<int>(rec->seq.objects.size()); ++k) {
    const auto& obj = rec->seq.objects[static_cast<std::size_t>(k)];
    const auto it = records.find(obj.id);
    rec->keypoints.push_back(objectKeypoints(obj.cleaned_mesh, rec->scene->object(k), it == records.end() ? std::vector<int>{} : it->second.keypoint_vertices));
  }
  rec->targets = labellingTargets(rec->seq, rec->keypoints);
  for (const auto& t : rec->targets)
    rec->thumbnails.push_back(t.object < 0 ? cv::Mat()
                                           : keypointThumbnail(rec->scene->object(t.object),
                                                               rec->keypoints[static_cast<std::size_t>(t.object)][static_cast<std::size_t>(t.keypoint)], kThumbnailSize));
  // The latest annotation there is predicts what is seen: the joint stage's, else earlier ones.
  for (auto stage : {PipelineStage::Joint, PipelineStage::Sdf, PipelineStage::Initial}) {
    rec->annotation = readStageSet(rec->seq, rec->seq.folder, stage, *rec->scene);
    if (rec->annotation.present) {
      rec->annotation.name = stageLabel(stage);
      break;
    }
  }
  if (!rec->annotation.present) {
    rec->annotation = readRootSet(rec->seq, rec->seq.folder, *rec->scene);
    rec->annotation.name = rec->annotation.present ? "released annotation" : "";
  }
  return *recordings_.emplace(folder, std::move(rec)).first->second;
}

PreparedImage LabellingSource::prepare(const LabelImage& image) {
  std::lock_guard lock(mutex_);
  PreparedImage out;
  out.image = image;
  Recording* rec = nullptr;
  try {
    rec = &recording(image.sequence);
  } catch (const std::exception& e) {
    out.error = e.what();
    return out;
  }
  const auto& seq = rec->seq;
  out.targets = rec->targets;
  out.thumbnails = rec->thumbnails;  // cv::Mat shares the pixels
  out.predicted.assign(out.targets.size(), std::nullopt);
  out.annotation = rec->annotation.name;
  const auto cam = std::find_if(seq.realsense.begin(), seq.realsense.end(), [&](const auto& c) { return c.serial == image.serial; });
  if (cam == seq.realsense.end()) {
    out.error = seq.folder.string() + ": no RealSense view " + image.serial;
    return out;
  }
  const fs::path file = seq.colorPath(cam->serial, image.frame);
  try {
    out.bgr = io::readColorImage(file);
  } catch (const std::exception& e) {
    out.error = e.what();
  }
  if (!rec->annotation.present || !cam->world_from_cam || image.frame < 0 || image.frame >= seq.numFrames()) return out;

  // The rule of the ground-truth reference: a part counts where its rendered mask has enough
  // pixels, a point where it falls inside the image.
  const geometry::PinholeCamera pc{cam->K, *cam->world_from_cam, cam->width, cam->height};
  geometry::Rasterizer r(pc);
  r.clear();
  rec->scene->draw(r, rec->annotation.poses, image.frame);
  std::array<int, 256> pixels{};
  for (int y = 0; y < r.labels().rows; ++y)
    for (const auto* p = r.labels().ptr<std::uint8_t>(y), *e = p + r.labels().cols; p != e; ++p) ++pixels[*p];
  const auto inside = [&](const Eigen::Vector3d& X) -> std::optional<Eigen::Vector2d> {
    const auto p = pc.projectWorld(X);
    if (p && p->x() >= 0 && p->y() >= 0 && p->x() < cam->width && p->y() < cam->height) return Eigen::Vector2d(p->head<2>());
    return std::nullopt;
  };
  const auto f = static_cast<std::size_t>(image.frame);
  for (std::size_t i = 0; i < out.targets.size(); ++i) {
    const auto& t = out.targets[i];
    if (t.object >= 0) {
      const auto k = static_cast<std::size_t>(t.object);
      if (k >= rec->annotation.poses.objects.size() || f >= rec->annotation.poses.objects[k].size() || !rec->annotation.poses.objects[k][f] || pixels[k + 1] < minVisiblePx_) continue;
      out.predicted[i] = inside(*rec->annotation.poses.objects[k][f] * rec->keypoints[k][static_cast<std::size_t>(t.keypoint)]);
    } else {
      const auto& joints = rec->annotation.joints[static_cast<std::size_t>(t.side)];
      if (f >= joints.size() || !joints[f] || pixels[static_cast<std::size_t>(5 + t.side)] < minVisiblePx_) continue;
      out.predicted[i] = inside((*joints[f])[static_cast<std::size_t>(t.joint)]);
    }
  }
  return out;
}

}  // namespace hocap::eval
