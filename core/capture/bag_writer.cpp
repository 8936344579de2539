// C++17 (see CMakeLists.txt): ROS 1's message headers do not build as C++20.
#include "capture/bag_writer.h"

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <rosbag/bag.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>

namespace hocap::capture {
namespace {

ros::Time rosTime(std::int64_t ns) {
  ros::Time t;
  t.fromNSec(static_cast<std::uint64_t>(ns));
  return t;
}

}  // namespace

struct BagWriter::Impl {
  std::filesystem::path path;
  rosbag::Bag bag;
  bool open = false;

  template <typename F> void guarded(const std::string& topic, F&& f) {
    try {
      f();
    } catch (const std::exception& e) {
      throw BagError(path.string() + ": cannot write topic " + topic + ": " + e.what());
    }
  }
};

// Not through io::writeFileAtomic: rosbag streams chunks to the path it opens and seeks back to
// patch its header and index at close, so the bag cannot be built in memory; and this file is
// built as C++17 (ROS 1's headers), which atomic_write.h (std::span) is not. The bags written
// here are the tests' and the import benchmark's own inputs, made in their scratch folders, not
// files of a user's recording.
BagWriter::BagWriter(const std::filesystem::path& bag, bool lz4) : impl_(std::make_unique<Impl>()) {
  impl_->path = bag;
  impl_->guarded("(open)", [&] {
    impl_->bag.open(bag.string(), rosbag::bagmode::Write);
    impl_->bag.setCompression(lz4 ? rosbag::compression::LZ4 : rosbag::compression::Uncompressed);
  });
  impl_->open = true;
}

BagWriter::~BagWriter() {
  try {
    close();
  } catch (...) {
  }
}

void BagWriter::writeImage(const std::string& topic, const BagImage& image, std::int64_t record_ns) {
  const ros::Time when = rosTime(record_ns ? record_ns : image.stamp_ns);
  impl_->guarded(topic, [&] {
    if (image.compressed) {
      sensor_msgs::CompressedImage msg;
      msg.header.stamp = rosTime(image.stamp_ns);
      msg.format = image.format;
      msg.data = image.data;
      impl_->bag.write(topic, when, msg);
    } else {
      sensor_msgs::Image msg;
      msg.header.stamp = rosTime(image.stamp_ns);
      msg.width = static_cast<std::uint32_t>(image.width);
      msg.height = static_cast<std::uint32_t>(image.height);
      msg.encoding = image.encoding;
      msg.is_bigendian = image.big_endian ? 1 : 0;
      msg.step = image.step;
      msg.data = image.data;
      impl_->bag.write(topic, when, msg);
    }
  });
}

void BagWriter::writePose(const std::string& topic, const BagPose& pose, bool as_transform, std::int64_t record_ns) {
  const ros::Time when = rosTime(record_ns ? record_ns : pose.stamp_ns);
  impl_->guarded(topic, [&] {
    if (as_transform) {
      geometry_msgs::TransformStamped msg;
      msg.header.stamp = rosTime(pose.stamp_ns);
      msg.transform.rotation.x = pose.qx, msg.transform.rotation.y = pose.qy;
      msg.transform.rotation.z = pose.qz, msg.transform.rotation.w = pose.qw;
      msg.transform.translation.x = pose.tx, msg.transform.translation.y = pose.ty, msg.transform.translation.z = pose.tz;
      impl_->bag.write(topic, when, msg);
    } else {
      geometry_msgs::PoseStamped msg;
      msg.header.stamp = rosTime(pose.stamp_ns);
      msg.pose.orientation.x = pose.qx, msg.pose.orientation.y = pose.qy;
      msg.pose.orientation.z = pose.qz, msg.pose.orientation.w = pose.qw;
      msg.pose.position.x = pose.tx, msg.pose.position.y = pose.ty, msg.pose.position.z = pose.tz;
      impl_->bag.write(topic, when, msg);
    }
  });
}

void BagWriter::close() {
  if (!impl_->open) return;
  impl_->open = false;
  impl_->guarded("(close)", [&] { impl_->bag.close(); });
}

}  // namespace hocap::capture
