#pragma once
// A capture session recorded as a ROS 1 bag, as the rig's drivers would publish it: 8
// RealSense colour + aligned depth streams at ~30 Hz with stamp jitter, the HoloLens PV at its
// own rate and its head poses at another, plus the calibration folder that goes with it. The
// tests and the import benchmark record these instead of a real rig. Every image carries which
// message it is (a binary code in its corner), so a test can check which one a frame took.
#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "capture/pose_interpolation.h"

namespace hocap::capture {

struct RigBagSpec {
  std::filesystem::path bag;
  std::filesystem::path calibration;  // written here (the HO-Cap calibration layout)
  double seconds = 1.5;
  double fps = 30;
  double jitter_ms = 2;               // uniform +- on every stamp
  int width = 640, height = 480;      // RealSense colour and depth
  bool compressed_color = false;      // sensor_msgs/CompressedImage JPEG on .../image_raw/compressed
  bool depth_float = false;           // 32FC1 metres instead of 16UC1 millimetres
  std::vector<std::pair<int, int>> dropped;  // (camera, message) left out of the bag
  std::pair<int, int> swapped{-1, -1};  // (camera, message): its stamp and the next one's exchanged
  std::string color_encoding = "bgr8";  // raw colour's label (the tests write unknown ones)
  bool hololens = true;
  double pv_fps = 15;
  int pv_width = 1280, pv_height = 720;
  double pose_hz = 60;
  bool pose_as_transform = false;     // TransformStamped instead of PoseStamped
  bool lz4 = false;
  std::uint64_t seed = 1;
};

struct RigBagTruth {
  std::vector<std::string> serials;          // [0] = master
  std::vector<std::vector<std::int64_t>> color_stamps;  // per camera, per message index (dropped ones too)
  std::vector<std::vector<std::int64_t>> depth_stamps;
  std::vector<std::int64_t> pv_stamps;
  std::vector<TimedPose> poses;              // as written
  double bytes = 0;                          // image payload written
};

RigBagTruth writeRigBag(const RigBagSpec& spec);
// The head's true pose at any time (what the pose stream samples).
TimedPose rigHeadPose(std::int64_t stamp_ns, std::uint64_t seed);
// The message index a colour image carries, read back (survives JPEG); -1 if unreadable.
int readMessageCode(const cv::Mat& bgr);
// The depth (mm) a depth image of `camera` carries in its code block for message `index`.
std::uint16_t depthCode(int camera, int index);
// Where that block is: the top-left 24 x 24 pixels.
inline constexpr int kDepthCodeSize = 24;

}  // namespace hocap::capture
