#pragma once
// Writes a ROS 1 bag through librosbag-storage: what the tests and the import benchmark record
// instead of a capture rig. Like BagReader, no ROS type in the header (C++17 inside).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "capture/bag_reader.h"

namespace hocap::capture {

class BagWriter {
 public:
  // lz4: chunks compressed as rosbag record --lz4 does. Throws BagError.
  explicit BagWriter(const std::filesystem::path& bag, bool lz4 = false);
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  // record_ns: when the recorder received it (0: the stamp).
  void writeImage(const std::string& topic, const BagImage& image, std::int64_t record_ns = 0);
  void writePose(const std::string& topic, const BagPose& pose, bool as_transform = false, std::int64_t record_ns = 0);
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hocap::capture
