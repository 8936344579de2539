#pragma once
// One ROS 1 bag, read through Debian's librosbag-storage (the real library, no parser of our
// own). The header has no ROS type in it: ROS 1's message headers build only as C++17, and
// everything that uses the bag stays C++20. Not thread-safe: rosbag reads through one buffer.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace hocap::capture {

// Every error of a bag names the bag, and the topic and time where there is one.
class BagError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct BagTopic {
  std::string topic;
  std::string datatype;  // "sensor_msgs/Image", ...
  std::size_t messages = 0;
};

// The times of one message: its header stamp (when the sensor took it) and when the recorder
// wrote it. Synchronisation uses the header stamp.
struct BagStamp {
  std::int64_t stamp_ns = 0;
  std::int64_t record_ns = 0;
};

// sensor_msgs/Image or sensor_msgs/CompressedImage, as stored.
struct BagImage {
  std::int64_t stamp_ns = 0;
  bool compressed = false;
  std::string encoding;  // Image: "rgb8", "16UC1", ...
  std::string format;    // CompressedImage: "jpeg", "rgb8; jpeg compressed bgr8", ...
  int width = 0, height = 0;  // Image only
  std::uint32_t step = 0;
  bool big_endian = false;
  std::vector<std::uint8_t> data;
};

// geometry_msgs/PoseStamped or TransformStamped: quaternion xyzw and translation.
struct BagPose {
  std::int64_t stamp_ns = 0;
  double qx = 0, qy = 0, qz = 0, qw = 1;
  double tx = 0, ty = 0, tz = 0;
};

class BagReader {
 public:
  // Throws BagError: missing, not a bag, truncated (no index: rosbag needs one to read).
  explicit BagReader(const std::filesystem::path& bag);
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  const std::filesystem::path& path() const;
  std::vector<BagTopic> topics() const;
  const BagTopic* topic(const std::string& name) const;
  double durationSeconds() const;  // from the first to the last record time

  // Stamps of every message on `topic`, in the order they were recorded. Reads each message's
  // header only. Throws BagError naming topic and time when a message cannot be read.
  std::vector<BagStamp> stamps(const std::string& topic) const;
  BagImage image(const std::string& topic, std::size_t index) const;
  BagPose pose(const std::string& topic, std::size_t index) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hocap::capture
