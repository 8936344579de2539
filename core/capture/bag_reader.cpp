// C++17 (see CMakeLists.txt): ROS 1's message headers do not build as C++20.
#include "capture/bag_reader.h"

#include <console_bridge/console.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>

#include <cstdio>
#include <map>

namespace hocap::capture {
namespace {

// The first fields of every stamped message: std_msgs/Header's seq and stamp. Reading only
// these lets the synchronisation pass skip deserialising megabytes of pixels per message.
struct HeaderStamp {
  ros::Time stamp;
};

}  // namespace
}  // namespace hocap::capture

namespace ros::message_traits {
template <> struct MD5Sum<hocap::capture::HeaderStamp> {
  static const char* value() { return "*"; }  // "*" matches any connection
  static const char* value(const hocap::capture::HeaderStamp&) { return value(); }
};
template <> struct DataType<hocap::capture::HeaderStamp> {
  static const char* value() { return "*"; }
  static const char* value(const hocap::capture::HeaderStamp&) { return value(); }
};
template <> struct Definition<hocap::capture::HeaderStamp> {
  static const char* value() { return ""; }
  static const char* value(const hocap::capture::HeaderStamp&) { return value(); }
};
}  // namespace ros::message_traits

namespace ros::serialization {
template <> struct Serializer<hocap::capture::HeaderStamp> {
  template <typename Stream> static void read(Stream& stream, hocap::capture::HeaderStamp& m) {
    std::uint32_t seq = 0;
    stream.next(seq);
    stream.next(m.stamp);
  }
};
}  // namespace ros::serialization

namespace hocap::capture {
namespace {

std::string seconds(std::int64_t ns) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.3f s", static_cast<double>(ns) * 1e-9);
  return buf;
}

}  // namespace

struct BagReader::Impl {
  std::filesystem::path path;
  rosbag::Bag bag;
  std::vector<BagTopic> topics;
  std::map<std::string, std::vector<rosbag::MessageInstance>> messages;  // per topic, record order
  double duration = 0;

  const rosbag::MessageInstance& at(const std::string& topic, std::size_t index) const {
    const auto it = messages.find(topic);
    if (it == messages.end()) throw BagError(path.string() + ": no topic " + topic);
    if (index >= it->second.size())
      throw BagError(path.string() + ": topic " + topic + " has " + std::to_string(it->second.size()) + " messages, not " +
                     std::to_string(index + 1));
    return it->second[index];
  }

  // Wraps rosbag's and ros::serialization's exceptions: they name neither bag nor topic.
  template <typename F> auto guarded(const rosbag::MessageInstance& m, F&& f) const {
    try {
      return f();
    } catch (const BagError&) {
      throw;
    } catch (const std::exception& e) {
      throw BagError(path.string() + ": topic " + m.getTopic() + ", message recorded at " +
                     seconds(static_cast<std::int64_t>(m.getTime().toNSec())) + ": cannot be read (" + e.what() +
                     "): the bag is corrupt");
    }
  }
};

BagReader::BagReader(const std::filesystem::path& bag) : impl_(std::make_unique<Impl>()) {
  impl_->path = bag;
  // rosbag logs through console_bridge as well as throwing; the exception is what we report.
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
  if (!std::filesystem::exists(bag)) throw BagError(bag.string() + ": file is missing");
  try {
    impl_->bag.open(bag.string(), rosbag::bagmode::Read);
    rosbag::View view(impl_->bag);
    std::map<std::string, std::string> types;
    for (const auto* c : view.getConnections()) types[c->topic] = c->datatype;
    for (const rosbag::MessageInstance& m : view) impl_->messages[m.getTopic()].push_back(m);
    for (const auto& [topic, type] : types) impl_->topics.push_back({topic, type, impl_->messages[topic].size()});
    if (view.size() > 0) impl_->duration = (view.getEndTime() - view.getBeginTime()).toSec();
  } catch (const rosbag::BagUnindexedException&) {
    throw BagError(bag.string() + ": the bag has no index (truncated, or its recording was interrupted); "
                   "`rosbag reindex` can rebuild it");
  } catch (const std::exception& e) {
    throw BagError(bag.string() + ": not a readable ROS 1 bag (" + std::string(e.what()) +
                   "); a truncated bag can be repaired with `rosbag reindex`");
  }
}

BagReader::~BagReader() = default;

const std::filesystem::path& BagReader::path() const { return impl_->path; }
std::vector<BagTopic> BagReader::topics() const { return impl_->topics; }
double BagReader::durationSeconds() const { return impl_->duration; }

const BagTopic* BagReader::topic(const std::string& name) const {
  for (const auto& t : impl_->topics)
    if (t.topic == name) return &t;
  return nullptr;
}

std::vector<BagStamp> BagReader::stamps(const std::string& topic) const {
  std::vector<BagStamp> out;
  const auto it = impl_->messages.find(topic);
  if (it == impl_->messages.end()) return out;
  out.reserve(it->second.size());
  for (const auto& m : it->second) {
    out.push_back(impl_->guarded(m, [&] {
      const auto h = m.instantiate<HeaderStamp>();
      return BagStamp{static_cast<std::int64_t>(h->stamp.toNSec()), static_cast<std::int64_t>(m.getTime().toNSec())};
    }));
  }
  return out;
}

BagImage BagReader::image(const std::string& topic, std::size_t index) const {
  const auto& m = impl_->at(topic, index);
  return impl_->guarded(m, [&] {
    BagImage out;
    if (m.getDataType() == "sensor_msgs/CompressedImage") {
      auto msg = m.instantiate<sensor_msgs::CompressedImage>();
      if (!msg) throw BagError(impl_->path.string() + ": topic " + topic + ": sensor_msgs/CompressedImage of another definition (md5 " + m.getMD5Sum() + ")");
      out.stamp_ns = static_cast<std::int64_t>(msg->header.stamp.toNSec());
      out.compressed = true;
      out.format = msg->format;
      out.data = std::move(msg->data);
    } else if (m.getDataType() == "sensor_msgs/Image") {
      auto msg = m.instantiate<sensor_msgs::Image>();
      if (!msg) throw BagError(impl_->path.string() + ": topic " + topic + ": sensor_msgs/Image of another definition (md5 " + m.getMD5Sum() + ")");
      out.stamp_ns = static_cast<std::int64_t>(msg->header.stamp.toNSec());
      out.encoding = msg->encoding;
      out.width = static_cast<int>(msg->width);
      out.height = static_cast<int>(msg->height);
      out.step = msg->step;
      out.big_endian = msg->is_bigendian != 0;
      out.data = std::move(msg->data);
    } else {
      throw BagError(impl_->path.string() + ": topic " + topic + " holds " + m.getDataType() +
                     ", not sensor_msgs/Image or sensor_msgs/CompressedImage");
    }
    return out;
  });
}

BagPose BagReader::pose(const std::string& topic, std::size_t index) const {
  const auto& m = impl_->at(topic, index);
  return impl_->guarded(m, [&] {
    BagPose out;
    if (m.getDataType() == "geometry_msgs/PoseStamped") {
      auto msg = m.instantiate<geometry_msgs::PoseStamped>();
      if (!msg) throw BagError(impl_->path.string() + ": topic " + topic + ": geometry_msgs/PoseStamped of another definition");
      out.stamp_ns = static_cast<std::int64_t>(msg->header.stamp.toNSec());
      const auto& q = msg->pose.orientation;
      const auto& p = msg->pose.position;
      out = {out.stamp_ns, q.x, q.y, q.z, q.w, p.x, p.y, p.z};
    } else if (m.getDataType() == "geometry_msgs/TransformStamped") {
      auto msg = m.instantiate<geometry_msgs::TransformStamped>();
      if (!msg) throw BagError(impl_->path.string() + ": topic " + topic + ": geometry_msgs/TransformStamped of another definition");
      out.stamp_ns = static_cast<std::int64_t>(msg->header.stamp.toNSec());
      const auto& q = msg->transform.rotation;
      const auto& t = msg->transform.translation;
      out = {out.stamp_ns, q.x, q.y, q.z, q.w, t.x, t.y, t.z};
    } else {
      throw BagError(impl_->path.string() + ": topic " + topic + " holds " + m.getDataType() +
                     ", not geometry_msgs/PoseStamped or geometry_msgs/TransformStamped");
    }
    return out;
  });
}

}  // namespace hocap::capture
