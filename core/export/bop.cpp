#include "concurrency/parallel_for.h"
#include "export/bop.h"

#include <algorithm>
#include <charconv>
#include <limits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "export/export_files.h"
#include "export/mask_stats.h"
#include "geometry/rasterizer.h"
#include "io/annotation_files.h"
#include "io/atomic_write.h"
#include "io/format_error.h"
#include "io/image_io.h"
#include "io/mesh_io.h"
#include "io/object_list.h"
#include "io/yaml_fields.h"

namespace hocap::exporting {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

std::string id6(int v) {
  char b[16];
  std::snprintf(b, sizeof b, "%06d", v);
  return b;
}

Json rowMajor(const Eigen::Matrix3d& m) {
  Json a = Json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a.push_back(m(r, c));
  return a;
}

Json millimetres(const Eigen::Vector3d& t) { return Json::array({t.x() * 1000.0, t.y() * 1000.0, t.z() * 1000.0}); }

// A label's obj_poses row that holds a pose (the labels stage writes -1 where none is known).
std::optional<Eigen::Isometry3d> labelPose(const io::RowMatrix4f& m) {
  if (m(3, 3) != 1.0f) return std::nullopt;
  Eigen::Isometry3d T;
  T.matrix() = m.cast<double>();
  return T;
}

// BOP's models are PLY in millimetres; binary little-endian with float vertices.
std::vector<std::byte> plyMillimetres(const io::TriangleMesh& mesh) {
  std::string head = "ply\nformat binary_little_endian 1.0\ncomment HO-Cap Studio export, millimetres\nelement vertex " +
                     std::to_string(mesh.vertices.size()) + "\nproperty float x\nproperty float y\nproperty float z\n";
  const bool normals = mesh.normals.size() == mesh.vertices.size();
  if (normals) head += "property float nx\nproperty float ny\nproperty float nz\n";
  head += "element face " + std::to_string(mesh.faces.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  std::vector<std::byte> out(head.size());
  std::memcpy(out.data(), head.data(), head.size());
  const auto put = [&out](const void* p, std::size_t n) {
    const auto* b = static_cast<const std::byte*>(p);
    out.insert(out.end(), b, b + n);
  };
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3f v = mesh.vertices[i] * 1000.0f;
    put(v.data(), 12);
    if (normals) put(mesh.normals[i].data(), 12);
  }
  for (const auto& f : mesh.faces) {
    const std::uint8_t n = 3;
    put(&n, 1);
    const std::int32_t idx[3] = {f.x(), f.y(), f.z()};
    put(idx, 12);
  }
  return out;
}

// models_info.json's fields: the diameter (largest vertex distance) and the box, in mm.
Json modelInfo(const io::TriangleMesh& mesh) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e30), hi = -lo;
  for (const auto& v : mesh.vertices) {
    lo = lo.cwiseMin(v.cast<double>());
    hi = hi.cwiseMax(v.cast<double>());
  }
  // The exact diameter without all pairs (assimp splits vertices per face: 60000 of them for a
  // mesh of 10000): points sorted by distance r from the box centre, a pair (i, j) can beat d
  // only if r_i + r_j >= d (triangle inequality), which ends both loops early.
  const Eigen::Vector3d centre = (lo + hi) / 2;
  std::vector<std::pair<double, Eigen::Vector3d>> pts;
  pts.reserve(mesh.vertices.size());
  for (const auto& v : mesh.vertices) pts.emplace_back((v.cast<double>() - centre).norm(), v.cast<double>());
  std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  double d = 0;
  for (std::size_t i = 0; i < pts.size() && 2 * pts[i].first >= d; ++i)
    for (std::size_t j = i + 1; j < pts.size() && pts[i].first + pts[j].first >= d; ++j) d = std::max(d, (pts[i].second - pts[j].second).norm());
  const Eigen::Vector3d size = (hi - lo) * 1000.0;
  return Json{{"diameter", d * 1000.0}, {"min_x", lo.x() * 1000.0}, {"min_y", lo.y() * 1000.0}, {"min_z", lo.z() * 1000.0},
              {"size_x", size.x()},                 {"size_y", size.y()},        {"size_z", size.z()}};
}

// The object alone at its label pose: the whole silhouette inside the image (the `mask`), and
// its box including what lies outside the image (bbox_obj), from a canvas three times as
// large when the silhouette reaches the border, as the BOP toolkit's calc_gt_info does.
struct AloneRender {
  cv::Mat mask;  // CV_8UC1 0/255, image size
  MaskStats inImage;
  std::array<int, 4> bboxObj{-1, -1, -1, -1};
};

AloneRender renderAlone(const io::Camera& cam, const io::TriangleMesh& mesh, const Eigen::Isometry3d& camFromModel) {
  geometry::RenderMesh rm;
  rm.vertices = &mesh.vertices;
  rm.faces = &mesh.faces;
  rm.world_from_object = camFromModel;  // the camera is the world here
  rm.label = 1;
  AloneRender out;
  geometry::Rasterizer r(geometry::PinholeCamera{cam.K, Eigen::Isometry3d::Identity(), cam.width, cam.height});
  r.clear();
  r.draw(rm);
  out.mask = r.labels() > 0;
  out.inImage = maskStats(out.mask);
  out.bboxObj = out.inImage.box();
  const auto& s = out.inImage;
  const bool touches = s.empty() || s.min_x == 0 || s.min_y == 0 || s.max_x == cam.width - 1 || s.max_y == cam.height - 1;
  if (touches) {
    Eigen::Matrix3d K = cam.K;
    K(0, 2) += cam.width;
    K(1, 2) += cam.height;
    geometry::Rasterizer big(geometry::PinholeCamera{K, Eigen::Isometry3d::Identity(), 3 * cam.width, 3 * cam.height});
    big.clear();
    big.draw(rm);
    const MaskStats b = maskStats(big.labels());
    if (!b.empty()) out.bboxObj = {b.min_x - cam.width, b.min_y - cam.height, b.max_x - b.min_x + 1, b.max_y - b.min_y + 1};
  }
  return out;
}

Json box(const std::array<int, 4>& b) { return Json::array({b[0], b[1], b[2], b[3]}); }

Eigen::Matrix3d matrix9(const nlohmann::json& a, const fs::path& file, const std::string& what) {
  if (!a.is_array() || a.size() != 9) throw io::FormatError(file, what + " must hold 9 numbers");
  Eigen::Matrix3d m;
  for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = a[static_cast<std::size_t>(i)].get<double>();
  return m;
}

Eigen::Vector3d vector3(const nlohmann::json& a, const fs::path& file, const std::string& what) {
  if (!a.is_array() || a.size() != 3) throw io::FormatError(file, what + " must hold 3 numbers");
  return {a[0].get<double>(), a[1].get<double>(), a[2].get<double>()};
}

// A BOP image id ("000012"): std::stoi would throw out_of_range for "99999999999" (not caught
// as a FormatError) and take "12abc" as 12.
int imageId(const std::string& key, const fs::path& file) {
  int id = 0;
  const auto [end, ec] = std::from_chars(key.data(), key.data() + key.size(), id);
  if (ec != std::errc() || end != key.data() + key.size() || key.empty() || id < 0)
    throw io::FormatError(file, "image id '" + key.substr(0, 40) + "' is not a number from 0 to " + std::to_string(std::numeric_limits<int>::max()));
  return id;
}

}  // namespace

fs::path bopSceneDir(const fs::path& out, int sceneId) { return out / kBopSplit / id6(sceneId); }

ExportSummary exportBop(const ExportInput& in, const fs::path& out, const ExportProgress& progress, int threads) {
  const auto& seq = *in.sequence;
  ExportSummary sum;
  sum.format = "bop";
  sum.out = out;
  const std::size_t K = seq.objects.size();
  if (K > 4) sum.warnings.push_back("more than 4 objects: seg_mask tells only objects 1..4 apart, mask_visib of the others is empty");

  // Models: PLY in mm, models_info.json, and what each obj_id is in HO-Cap's terms.
  std::vector<io::TriangleMesh> meshes;
  std::vector<int> objIds;
  Json info = Json::object(), mapping = Json::object();
  for (std::size_t k = 0; k < K; ++k) {
    meshes.push_back(io::loadMesh(seq.objects[k].cleaned_mesh));
    const int objId = static_cast<int>(in.class_inds[k]) + 1;
    objIds.push_back(objId);
    const std::string key = std::to_string(objId);
    io::writeFileAtomic(out / "models" / ("obj_" + id6(objId) + ".ply"), plyMillimetres(meshes.back()));
    info[key] = modelInfo(meshes.back());
    mapping[key] = Json{{"hocap_id", seq.objects[k].id},
                        {"name", in.class_names[k]},
                        {"class_index", in.class_inds[k]},
                        {"seg_mask_value", k < 4 ? static_cast<int>(k) + 1 : -1},
                        {"mesh", seq.objects[k].cleaned_mesh.string()}};
    sum.files += 1;
  }
  writeJsonAtomic(out / "models" / "models_info.json", info);
  writeJsonAtomic(out / "models" / "hocap_objects.json", mapping);
  sum.files += 2;

  // Per image (in parallel, kept by index): its scene_camera, scene_gt and scene_gt_info
  // entries; its rgb, depth and mask files are written on the way.
  struct ImageResult {
    Json camera, gt, gtInfo;
    int files = 0, instances = 0;
    fs::path missingColor;
  };
  auto results = forEachImage<ImageResult>(in, threads, progress, [&](const LabelledImage& im, const io::Camera& cam, ImageResult& r,
                                                                             SharedProgress& shared) {
    const fs::path dir = bopSceneDir(out, im.camera + 1);
    const Eigen::Isometry3d camFromWorld = cam.world_from_cam->inverse();
    const auto label = io::readLabelFrame(im.label, cam.height, cam.width);
    if (label.obj_poses.size() != K) throw io::FormatError(im.label, "obj_poses holds " + std::to_string(label.obj_poses.size()) + " objects, meta lists " + std::to_string(K));
    r.camera = Json{{"cam_K", rowMajor(cam.K)}, {"depth_scale", 1.0}, {"cam_R_w2c", rowMajor(camFromWorld.linear())}, {"cam_t_w2c", millimetres(camFromWorld.translation())}};
    cv::Mat depth;
    if (fs::exists(im.depth)) {
      copyFileAtomic(im.depth, dir / "depth" / (id6(im.frame) + ".png"));
      depth = io::readDepthImage(im.depth);
      if (depth.size() != cv::Size(cam.width, cam.height)) depth.release();
      ++r.files;
    }
    if (fs::exists(im.color)) {
      copyFileAtomic(im.color, dir / "rgb" / (id6(im.frame) + ".jpg"));
      ++r.files;
    } else {
      r.missingColor = im.color;
    }
    r.gt = Json::array();
    r.gtInfo = Json::array();
    for (std::size_t k = 0; k < K; ++k) {
      const auto pose = labelPose(label.obj_poses[k]);
      if (!pose) continue;
      r.gt.push_back(Json{{"cam_R_m2c", rowMajor(pose->linear())}, {"cam_t_m2c", millimetres(pose->translation())}, {"obj_id", objIds[k]}});
      const AloneRender alone = renderAlone(cam, meshes[k], *pose);
      const cv::Mat visib = k < 4 ? cv::Mat(label.seg_mask == static_cast<int>(k) + 1) : cv::Mat::zeros(label.seg_mask.size(), CV_8UC1);
      const MaskStats v = maskStats(visib);
      long valid = 0;
      if (!depth.empty()) valid = cv::countNonZero(alone.mask & (depth > 0));
      const long all = alone.inImage.count;
      r.gtInfo.push_back(Json{{"bbox_obj", box(alone.bboxObj)},
                              {"bbox_visib", box(v.box())},
                              {"px_count_all", all},
                              {"px_count_valid", valid},
                              {"px_count_visib", v.count},
                              {"visib_fract", all > 0 ? std::min(1.0, static_cast<double>(v.count) / static_cast<double>(all)) : 0.0}});
      const std::string name = id6(im.frame) + "_" + id6(r.instances) + ".png";
      io::writeMaskPng(dir / "mask" / name, alone.mask);
      io::writeMaskPng(dir / "mask_visib" / name, visib);
      r.files += 2;
      ++r.instances;
    }
    shared.step("bop " + cam.serial);
  });

  // One scene per camera, its images in frame order.
  std::map<int, std::vector<std::size_t>> byCamera;
  for (std::size_t i = 0; i < in.images.size(); ++i) byCamera[in.images[i].camera].push_back(i);
  Json scenes = Json::array();
  std::vector<fs::path> missingColor;
  for (const auto& [c, indices] : byCamera) {
    const auto& cam = seq.realsense[static_cast<std::size_t>(c)];
    const int sceneId = c + 1;
    const fs::path dir = bopSceneDir(out, sceneId);
    Json sceneCamera = Json::object(), sceneGt = Json::object(), sceneGtInfo = Json::object();
    for (const std::size_t i : indices) {
      auto& r = results[i];
      const std::string imId = std::to_string(in.images[i].frame);
      sceneCamera[imId] = std::move(r.camera);
      sceneGt[imId] = std::move(r.gt);
      sceneGtInfo[imId] = std::move(r.gtInfo);
      sum.files += r.files;
      sum.instances += r.instances;
      ++sum.images;
      if (!r.missingColor.empty()) missingColor.push_back(r.missingColor);
    }
    writeJsonAtomic(dir / "scene_camera.json", sceneCamera);
    writeJsonAtomic(dir / "scene_gt.json", sceneGt);
    writeJsonAtomic(dir / "scene_gt_info.json", sceneGtInfo);
    sum.files += 3;
    scenes.push_back(Json{{"scene_id", sceneId}, {"serial", cam.serial}, {"folder", std::string(kBopSplit) + "/" + id6(sceneId)}, {"images", indices.size()}});
  }

  if (!missingColor.empty()) sum.warnings.push_back(countedWarning(missingColor, "colour images missing, their rgb/ images left out"));

  // camera.json: BOP's one camera of the dataset (the first); each image has its own K anyway.
  const auto& first = in.camera(in.images.front());
  writeJsonAtomic(out / "camera.json", Json{{"cx", first.K(0, 2)}, {"cy", first.K(1, 2)}, {"depth_scale", 1.0}, {"fx", first.K(0, 0)},
                                            {"fy", first.K(1, 1)}, {"height", first.height}, {"width", first.width}});
  writeJsonAtomic(out / "scenes.json", Json{{"sequence", seq.folder.string()}, {"split", kBopSplit}, {"scenes", scenes}});
  std::string readme =
      "BOP export of the HO-Cap sequence " + seq.folder.string() +
      "\n\nOne BOP scene per RealSense camera; image id = HO-Cap frame index.\n"
      "scene id -> camera serial (also in scenes.json):\n";
  for (const auto& s : scenes) readme += "  " + id6(s["scene_id"].get<int>()) + "  " + s["serial"].get<std::string>() + "\n";
  readme +=
      "\nobj_id = row of hocap-objects.tsv + 1 (obj_class_inds + 1); models/hocap_objects.json names them.\n"
      "Units: mm (cam_t_m2c, cam_t_w2c, models); depth/ is uint16 mm (depth_scale 1).\n"
      "mask/: the object rendered alone at its label pose; mask_visib/: its pixels in the label's seg_mask.\n";
  io::writeFileAtomic(out / "README.txt", readme);
  sum.files += 3;
  sum.detail = std::to_string(scenes.size()) + " scenes";
  return sum;
}

BopScene readBopScene(const fs::path& sceneDir) {
  BopScene scene;
  const auto camPath = sceneDir / "scene_camera.json";
  const nlohmann::json cams = io::loadJsonFile(camPath);  // bounded: size, nesting, numbers
  // A value of another type (a list for an object, text for a number): a FormatError naming the file.
  io::readJsonFields(camPath, [&] {
    for (const auto& [key, c] : cams.items()) {
      BopImageCamera bc;
      bc.K = matrix9(c.at("cam_K"), camPath, "cam_K of image " + key);
      bc.depth_scale = c.value("depth_scale", 1.0);
      if (c.contains("cam_R_w2c") && c.contains("cam_t_w2c")) {
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.linear() = matrix9(c["cam_R_w2c"], camPath, "cam_R_w2c of image " + key);
        T.translation() = vector3(c["cam_t_w2c"], camPath, "cam_t_w2c of image " + key) / 1000.0;
        bc.cam_from_world = T;
      }
      scene.cameras[imageId(key, camPath)] = bc;
    }
  });
  const auto gtPath = sceneDir / "scene_gt.json";
  const nlohmann::json gt = io::loadJsonFile(gtPath);
  io::readJsonFields(gtPath, [&] {
    for (const auto& [key, list] : gt.items()) {
      auto& out = scene.gt[imageId(key, gtPath)];
      for (const auto& g : list) {
        BopGt b;
        b.obj_id = io::jsonIntValue(g.at("obj_id"), "obj_id of image " + key, gtPath);
        b.cam_from_model.linear() = matrix9(g.at("cam_R_m2c"), gtPath, "cam_R_m2c of image " + key);
        b.cam_from_model.translation() = vector3(g.at("cam_t_m2c"), gtPath, "cam_t_m2c of image " + key) / 1000.0;
        out.push_back(b);
      }
    }
  });
  return scene;
}

}  // namespace hocap::exporting
