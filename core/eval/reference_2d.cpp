#include "eval/reference_2d.h"

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "geometry/pinhole_camera.h"
#include "io/format_error.h"
#include "io/image_io.h"
#include "io/yaml_fields.h"
#include "io/layout_paths.h"

namespace hocap::eval {
namespace fs = std::filesystem;
namespace {

Points2D project(const geometry::PinholeCamera& cam, const std::vector<Eigen::Vector3d>& world) {
  Points2D out;
  for (const auto& X : world) {
    const auto p = cam.projectWorld(X);
    if (p && p->x() >= 0 && p->y() >= 0 && p->x() < cam.width && p->y() < cam.height) out.emplace_back(p->head<2>());
    else out.emplace_back(std::nullopt);
  }
  return out;
}

bool anyPoint(const Points2D& p) {
  for (const auto& x : p)
    if (x) return true;
  return false;
}

Points2D readPoints(const nlohmann::json& j, const fs::path& file, const std::string& where) {
  if (!j.is_array()) throw io::FormatError(file, where + ": expected a list of [u, v] or null");
  Points2D out;
  for (const auto& p : j) {
    if (p.is_null()) out.emplace_back(std::nullopt);
    else if (p.is_array() && p.size() == 2 && p[0].is_number() && p[1].is_number()) out.emplace_back(Eigen::Vector2d(p[0].get<double>(), p[1].get<double>()));
    else throw io::FormatError(file, where + ": each point must be [u, v] or null");
  }
  return out;
}

// The body of readValidationLabels; its nlohmann errors are mapped by the caller.
Reference2D labelsFromJson(const nlohmann::json& j, const fs::path& file, const io::Sequence& seq,
                           std::vector<std::vector<Eigen::Vector3d>> defaultKeypoints) {
  Reference2D out;
  out.source = file.string();
  out.object_keypoints = std::move(defaultKeypoints);
  const int K = static_cast<int>(seq.objects.size());
  const auto objectIndex = [&](const std::string& id) {
    for (int k = 0; k < K; ++k)
      if (seq.objects[static_cast<std::size_t>(k)].id == id) return k;
    throw io::FormatError(file, "object '" + id + "' is not an object of " + seq.folder.string());
  };
  if (j.contains("object_keypoints")) {
    for (const auto& [id, pts] : j["object_keypoints"].items()) {
      const int k = objectIndex(id);
      std::vector<Eigen::Vector3d> kp;
      for (const auto& p : pts) {
        if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() || !p[2].is_number())
          throw io::FormatError(file, "object_keypoints/" + id + ": each keypoint must be [x, y, z]");
        kp.emplace_back(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
      }
      out.object_keypoints[static_cast<std::size_t>(k)] = std::move(kp);
    }
  }
  for (std::size_t i = 0; i < j["images"].size(); ++i) {
    const auto& e = j["images"][i];
    const std::string where = "images[" + std::to_string(i) + "]";
    if (!e.is_object() || !e.contains("serial") || !e["serial"].is_string() || !e.contains("frame") || !e["frame"].is_number_integer())
      throw io::FormatError(file, where + ": needs \"serial\" (string) and \"frame\" (integer)");
    ImageReference img;
    img.view = -1;
    for (std::size_t v = 0; v < seq.realsense.size(); ++v)
      if (seq.realsense[v].serial == e["serial"].get<std::string>()) img.view = static_cast<int>(v);
    if (img.view < 0) throw io::FormatError(file, where + ": serial " + e["serial"].get<std::string>() + " is not a RealSense camera of the sequence");
    // jsonIntValue: get<int>() would wrap 2^32 + 5 to 5, a frame of the recording.
    img.frame = io::jsonIntValue(e["frame"], where + ".frame", file);
    if (img.frame < 0 || img.frame >= seq.numFrames())
      throw io::FormatError(file, where + ": frame " + std::to_string(img.frame) + " outside 0.." + std::to_string(seq.numFrames() - 1));
    img.objects.resize(static_cast<std::size_t>(K));
    if (e.contains("objects"))
      for (const auto& [id, pts] : e["objects"].items()) {
        const int k = objectIndex(id);
        auto p = readPoints(pts, file, where + ".objects." + id);
        if (p.size() != out.object_keypoints[static_cast<std::size_t>(k)].size())
          throw io::FormatError(file, where + ".objects." + id + ": " + std::to_string(p.size()) + " points, the object has " +
                                          std::to_string(out.object_keypoints[static_cast<std::size_t>(k)].size()) + " keypoints");
        img.objects[static_cast<std::size_t>(k)] = std::move(p);
      }
    for (int s = 0; s < 2; ++s) {
      const char* side = s == 0 ? "right" : "left";
      if (!e.contains(side) || e[side].is_null()) continue;
      auto p = readPoints(e[side], file, where + "." + side);
      if (p.size() != 21) throw io::FormatError(file, where + "." + side + ": " + std::to_string(p.size()) + " joints, expected 21");
      img.hands[static_cast<std::size_t>(s)] = std::move(p);
    }
    out.images.push_back(std::move(img));
  }
  return out;
}

}  // namespace

Reference2D referenceFromGroundTruth(const io::Sequence& seq, const AnnotationSet& truth,
                                     std::vector<std::vector<Eigen::Vector3d>> objectKeypoints, int minVisiblePx) {
  Reference2D out;
  out.source = "ground truth";
  out.object_keypoints = std::move(objectKeypoints);
  const int K = static_cast<int>(seq.objects.size());
  for (std::size_t v = 0; v < seq.realsense.size(); ++v) {
    const auto& c = seq.realsense[v];
    if (!c.world_from_cam) continue;
    const geometry::PinholeCamera cam{c.K, *c.world_from_cam, c.width, c.height};
    for (int f = 0; f < seq.numFrames(); ++f) {
      const fs::path maskFile = seq.folder / io::paths::kTruthMasks / c.serial / ("mask_" + io::frameId(f) + ".png");
      std::array<int, 7> visible{};
      const bool haveMask = fs::exists(maskFile);
      if (haveMask) {
        const cv::Mat mask = io::readMaskImage(maskFile);
        for (int y = 0; y < mask.rows; ++y)
          for (const auto* p = mask.ptr<std::uint8_t>(y), *e = p + mask.cols; p != e; ++p)
            if (*p < visible.size()) ++visible[*p];
      }
      const auto seen = [&](int label) { return !haveMask || visible[static_cast<std::size_t>(label)] >= minVisiblePx; };
      ImageReference img;
      img.view = static_cast<int>(v);
      img.frame = f;
      img.objects.resize(static_cast<std::size_t>(K));
      bool any = false;
      for (int k = 0; k < K && k < static_cast<int>(truth.poses.objects.size()); ++k) {
        const auto& pose = truth.poses.objects[static_cast<std::size_t>(k)][static_cast<std::size_t>(f)];
        if (!pose || !seen(k + 1)) continue;
        std::vector<Eigen::Vector3d> world;
        for (const auto& x : out.object_keypoints[static_cast<std::size_t>(k)]) world.push_back(*pose * x);
        auto pts = project(cam, world);
        if (anyPoint(pts)) img.objects[static_cast<std::size_t>(k)] = std::move(pts), any = true;
      }
      for (int s = 0; s < 2; ++s) {
        const auto& j = truth.joints[static_cast<std::size_t>(s)][static_cast<std::size_t>(f)];
        if (!j || !seen(5 + s)) continue;
        auto pts = project(cam, std::vector<Eigen::Vector3d>(j->begin(), j->end()));
        if (anyPoint(pts)) img.hands[static_cast<std::size_t>(s)] = std::move(pts), any = true;
      }
      if (any) out.images.push_back(std::move(img));
    }
  }
  return out;
}

nlohmann::json readLabelsFile(const fs::path& file) {
  const nlohmann::json j = io::loadJsonFile(file);
  if (!j.is_object() || !j.contains("images") || !j["images"].is_array()) throw io::FormatError(file, "needs \"images\": [...]");
  return j;
}

Reference2D readValidationLabels(const fs::path& file, const io::Sequence& seq, std::vector<std::vector<Eigen::Vector3d>> defaultKeypoints) {
  const nlohmann::json j = readLabelsFile(file);
  return io::readJsonFields(file, [&] { return labelsFromJson(j, file, seq, std::move(defaultKeypoints)); });
}

}  // namespace hocap::eval
