#include "capture/topic_map.h"

#include "capture/bag_reader.h"
#include "io/calibration.h"
#include "io/format_error.h"
#include "io/yaml_fields.h"

namespace hocap::capture {

TopicMap defaultTopicMap(const std::vector<std::string>& serials, const std::string& master,
                         const std::string& hololensSerial) {
  TopicMap map;
  map.master = master;
  for (const auto& s : serials)
    if (io::serialsMatch(s, master)) map.master = s;  // the extrinsics key's spelling, leading zeros and all
  for (const auto& s : serials) map.realsense.push_back({s, "/" + s + "/color/image_raw", "/" + s + "/aligned_depth_to_color/image_raw"});
  if (!hololensSerial.empty()) map.hololens = HololensTopics{hololensSerial, "/hololens/pv/image_raw", "/hololens/pv/pose", Eigen::Isometry3d::Identity(), false};
  return map;
}

namespace {

std::string scalar(const YAML::Node& n, const std::string& key, const std::filesystem::path& file) {
  if (!n.IsScalar() || n.Scalar().empty()) throw io::FormatError(file, key + ": expected a topic name");
  return n.Scalar();
}

}  // namespace

void applyTopicMapYaml(TopicMap& map, const std::filesystem::path& file) {
  const YAML::Node root = io::loadYamlFile(file);
  if (!root.IsMap()) throw io::FormatError(file, "expected a map with master, realsense and hololens keys");
  for (const auto& kv : root) {
    const auto key = kv.first.Scalar();
    if (key != "master" && key != "realsense" && key != "hololens")
      throw io::FormatError(file, "unknown key '" + key + "' (expected master, realsense, hololens)");
  }
  if (root["master"]) {
    const auto m = io::yamlString(root, "master", file);
    bool found = false;
    for (const auto& c : map.realsense)
      if (io::serialsMatch(c.serial, m)) map.master = c.serial, found = true;
    if (!found) throw io::FormatError(file, "master: " + m + " is not a RealSense serial of the calibration");
  }
  if (const auto rs = root["realsense"]) {
    if (!rs.IsMap()) throw io::FormatError(file, "realsense: expected a map from serial to {color, depth}");
    for (const auto& kv : rs) {
      const auto serial = kv.first.Scalar();
      CameraTopics* cam = nullptr;
      for (auto& c : map.realsense)
        if (io::serialsMatch(c.serial, serial)) cam = &c;
      if (!cam) throw io::FormatError(file, "realsense." + serial + ": not a RealSense serial of the calibration");
      if (!kv.second.IsMap()) throw io::FormatError(file, "realsense." + serial + ": expected {color, depth}");
      for (const auto& f : kv.second) {
        const auto field = f.first.Scalar();
        if (field == "color") cam->color = scalar(f.second, "realsense." + serial + ".color", file);
        else if (field == "depth") cam->depth = scalar(f.second, "realsense." + serial + ".depth", file);
        else throw io::FormatError(file, "realsense." + serial + ": unknown key '" + field + "' (expected color, depth)");
      }
    }
  }
  if (const auto hl = root["hololens"]) {
    if (hl.IsScalar() && (hl.Scalar() == "none" || hl.Scalar() == "false")) {
      map.hololens.reset();
      return;
    }
    if (!hl.IsMap()) throw io::FormatError(file, "hololens: expected {serial, color, pose} or none");
    HololensTopics h = map.hololens.value_or(HololensTopics{"hololens_kv5h72", "/hololens/pv/image_raw", "/hololens/pv/pose", Eigen::Isometry3d::Identity(), false});
    h.named = true;
    for (const auto& f : hl) {
      const auto field = f.first.Scalar();
      if (field == "serial") h.serial = scalar(f.second, "hololens.serial", file);
      else if (field == "color") h.color = scalar(f.second, "hololens.color", file);
      else if (field == "pose") h.pose = scalar(f.second, "hololens.pose", file);
      else if (field == "world_from_pose") {
        const auto v = io::yamlDoubles(hl, "world_from_pose", file, 12);
        io::Rigid34 m;
        for (int i = 0; i < 12; ++i) m(i / 4, i % 4) = v[static_cast<std::size_t>(i)];
        if (const auto why = io::rigidTransformProblem(m)) throw io::FormatError(file, "hololens.world_from_pose: " + *why);
        h.world_from_pose = io::toIsometry(m);
      } else {
        throw io::FormatError(file, "hololens: unknown key '" + field + "' (expected serial, color, pose, world_from_pose)");
      }
    }
    map.hololens = h;
  }
}

std::vector<std::string> resolveAgainstBag(TopicMap& map, const BagReader& bag) {
  std::vector<std::string> notes;
  auto compressedTwin = [&](std::string& topic) {
    if (bag.topic(topic) || !bag.topic(topic + "/compressed")) return;
    notes.push_back(topic + " is not in the bag; using " + topic + "/compressed");
    topic += "/compressed";
  };
  for (auto& c : map.realsense) compressedTwin(c.color);
  if (map.hololens) {
    compressedTwin(map.hololens->color);
    if (!map.hololens->named && !bag.topic(map.hololens->color) && !bag.topic(map.hololens->pose)) {
      notes.push_back("no HoloLens topics (" + map.hololens->color + ", " + map.hololens->pose + ") in the bag: importing the RealSense cameras only");
      map.hololens.reset();
    }
  }
  return notes;
}

}  // namespace hocap::capture
