#pragma once
// Which bag topic carries which camera stream. Defaults follow realsense2_camera's naming
// (/<serial>/color/image_raw, /<serial>/aligned_depth_to_color/image_raw); a YAML map
// (`--topics`) overrides any of them:
//   master: "105322251564"                 # the stream whose stamps define the frames
//   realsense:
//     "105322251564": {color: /cam0/color/image_raw/compressed, depth: /cam0/depth/image_rect_raw}
//   hololens:                              # or `hololens: none` for a rig without one
//     serial: hololens_kv5h72
//     color: /hololens/pv/image_raw
//     pose: /hololens/pv/pose              # geometry_msgs/PoseStamped or TransformStamped
//     world_from_pose: [12 values]         # row-major 3x4, when the poses are not in the rig's world
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace hocap::capture {

class BagReader;

struct CameraTopics {
  std::string serial;
  std::string color;
  std::string depth;
};

struct HololensTopics {
  std::string serial;
  std::string color;
  std::string pose;
  Eigen::Isometry3d world_from_pose = Eigen::Isometry3d::Identity();
  bool named = false;  // set by the map: then a missing topic is an error, not "no HoloLens"
};

struct TopicMap {
  std::string master;                  // a serial of `realsense`
  std::vector<CameraTopics> realsense;  // in the calibration's order
  std::optional<HololensTopics> hololens;
};

TopicMap defaultTopicMap(const std::vector<std::string>& serials, const std::string& master,
                         const std::string& hololensSerial);
// Throws io::FormatError naming the map file and the key.
void applyTopicMapYaml(TopicMap& map, const std::filesystem::path& file);
// Where a default colour topic is absent but its image_transport "/compressed" twin is there,
// takes the twin; a default HoloLens that is not in the bag is left out. Returns what it did.
std::vector<std::string> resolveAgainstBag(TopicMap& map, const BagReader& bag);

}  // namespace hocap::capture
