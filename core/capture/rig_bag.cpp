#include "capture/rig_bag.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "capture/bag_writer.h"
#include "geometry/se3.h"
#include "synth/rig.h"

namespace hocap::capture {
namespace {

constexpr int kCodeBits = 12;
constexpr int kCodeCell = 16;  // pixels per bit: big enough for JPEG at any quality
constexpr std::int64_t kStart = 1697212800LL * 1'000'000'000LL + 50'000'000;  // 2023-10-13 16:00:00.05 UTC

// A textured background (so JPEG and PNG work as hard as on real images), then the code.
cv::Mat colorFor(const cv::Mat& base, int index) {
  cv::Mat img = base.clone();
  for (int b = 0; b < kCodeBits; ++b) {
    const bool one = (index >> b) & 1;
    cv::rectangle(img, cv::Rect(b * kCodeCell, 0, kCodeCell, kCodeCell), one ? cv::Scalar(255, 255, 255) : cv::Scalar(0, 0, 0), cv::FILLED);
  }
  return img;
}

cv::Mat textured(int w, int h, int seed) {
  cv::Mat noise(h / 8 + 1, w / 8 + 1, CV_8UC3);
  cv::RNG rng(static_cast<std::uint64_t>(seed) + 7);
  rng.fill(noise, cv::RNG::UNIFORM, 40, 220);
  cv::Mat img;
  cv::resize(noise, img, cv::Size(w, h), 0, 0, cv::INTER_CUBIC);
  cv::Mat fine(h, w, CV_8UC3);
  rng.fill(fine, cv::RNG::NORMAL, 0, 6);
  img += fine;
  return img;
}

cv::Mat depthFor(const cv::Mat& base, int camera, int index) {
  cv::Mat d = base.clone();
  d(cv::Rect(0, 0, kDepthCodeSize, kDepthCodeSize)).setTo(depthCode(camera, index));
  return d;
}

cv::Mat depthBase(int w, int h, int camera) {
  cv::Mat d(h, w, CV_16UC1);
  cv::RNG rng(static_cast<std::uint64_t>(camera) + 101);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c)  // a tilted table plane with sensor noise, some holes
      d.at<std::uint16_t>(r, c) = rng.uniform(0, 50) == 0 ? 0 : static_cast<std::uint16_t>(700 + r + c / 3 + rng.uniform(-3, 4));
  return d;
}

BagImage rawImage(std::int64_t stamp, const cv::Mat& m, const std::string& encoding) {
  BagImage im;
  im.stamp_ns = stamp;
  im.encoding = encoding;
  im.width = m.cols;
  im.height = m.rows;
  im.step = static_cast<std::uint32_t>(m.cols * m.elemSize());
  const cv::Mat c = m.isContinuous() ? m : m.clone();
  im.data.assign(c.data, c.data + c.total() * c.elemSize());
  return im;
}

BagImage jpegImage(std::int64_t stamp, const cv::Mat& bgr) {
  BagImage im;
  im.stamp_ns = stamp;
  im.compressed = true;
  im.format = "bgr8; jpeg compressed bgr8";
  std::vector<unsigned char> buf;
  cv::imencode(".jpg", bgr, buf, {cv::IMWRITE_JPEG_QUALITY, 90});
  im.data.assign(buf.begin(), buf.end());
  return im;
}

}  // namespace

std::uint16_t depthCode(int camera, int index) { return static_cast<std::uint16_t>(1000 + 200 * camera + index); }

int readMessageCode(const cv::Mat& bgr) {
  if (bgr.cols < kCodeBits * kCodeCell || bgr.rows < kCodeCell) return -1;
  int v = 0;
  for (int b = 0; b < kCodeBits; ++b) {
    const cv::Scalar m = cv::mean(bgr(cv::Rect(b * kCodeCell + 4, 4, kCodeCell - 8, kCodeCell - 8)));
    const double g = (m[0] + m[1] + m[2]) / 3;
    if (g > 80 && g < 175) return -1;
    if (g >= 175) v |= 1 << b;
  }
  return v;
}

TimedPose rigHeadPose(std::int64_t stamp_ns, std::uint64_t seed) {
  const double t = static_cast<double>(stamp_ns - kStart) * 1e-9;
  const double p = static_cast<double>(seed % 97) * 0.1;
  // A seated head: sway of centimetres, gaze turning by tens of degrees over seconds.
  const Eigen::Vector3d eye(0.05 * std::sin(0.9 * t + p), -0.62 + 0.04 * std::sin(0.7 * t), 0.62 + 0.02 * std::sin(1.3 * t + p));
  const Eigen::Vector3d target(0.2 * std::sin(0.8 * t + p), 0.05 * std::cos(0.6 * t), 0.08);
  const Eigen::Isometry3d pose = geometry::lookAt(eye, target);
  return {stamp_ns, Eigen::Quaterniond(pose.rotation()), pose.translation()};
}

RigBagTruth writeRigBag(const RigBagSpec& s) {
  RigBagTruth truth;
  auto rig = synth::makeHocapRig();
  const double scale = s.width / 640.0;
  for (auto& c : rig) {
    c.camera.width = s.width, c.camera.height = s.height;
    c.camera.K.topRows(2) *= scale;
  }
  auto pv = synth::hololensCamera();
  pv.K.topRows(2) *= s.pv_width / 1280.0;
  pv.width = s.pv_width, pv.height = s.pv_height;
  synth::writeRigCalibration(s.calibration, rig, pv, std::vector<double>(10, 0.0));

  std::mt19937_64 rng(s.seed);
  std::uniform_real_distribution<double> jitter(-s.jitter_ms * 1e6, s.jitter_ms * 1e6);
  std::uniform_real_distribution<double> latency(4e6, 9e6);
  const std::int64_t period = static_cast<std::int64_t>(1e9 / s.fps);
  const int messages = static_cast<int>(std::floor(s.seconds * s.fps));
  BagWriter bag(s.bag, s.lz4);
  // Messages go into the bag in the order the recorder would receive them.
  std::multimap<std::int64_t, std::pair<std::string, std::function<void()>>> order;
  std::vector<cv::Mat> bases, dbases;
  for (std::size_t c = 0; c < rig.size(); ++c) {
    truth.serials.push_back(rig[c].serial);
    bases.push_back(textured(s.width, s.height, static_cast<int>(c)));
    dbases.push_back(depthBase(s.width, s.height, static_cast<int>(c)));
    truth.color_stamps.emplace_back();
    truth.depth_stamps.emplace_back();
    const double camOffset = (static_cast<double>(c) - 3.5) * 0.3e6;  // cameras are triggered close, not together
    for (int i = 0; i < messages; ++i) {
      auto stamp = kStart + i * period + static_cast<std::int64_t>(camOffset + jitter(rng));
      // A swapped pair: the two messages keep their recording order, their stamps run backwards.
      if (static_cast<int>(c) == s.swapped.first && i == s.swapped.second) stamp += period;
      if (static_cast<int>(c) == s.swapped.first && i == s.swapped.second + 1) stamp -= period;
      const auto depthStamp = stamp + 100'000;  // aligned depth: the depth frame's own stamp
      truth.color_stamps.back().push_back(stamp);
      truth.depth_stamps.back().push_back(depthStamp);
      const bool drop = std::find(s.dropped.begin(), s.dropped.end(), std::make_pair(static_cast<int>(c), i)) != s.dropped.end();
      if (drop) continue;
      const std::string serial = rig[c].serial;
      const auto rec = kStart + i * period + static_cast<std::int64_t>(camOffset + latency(rng));
      const int cam = static_cast<int>(c);
      order.insert({rec, {serial, [&, stamp, serial, cam, i, rec] {
        const cv::Mat color = colorFor(bases[static_cast<std::size_t>(cam)], i);
        BagImage im = s.compressed_color ? jpegImage(stamp, color) : rawImage(stamp, color, s.color_encoding);
        truth.bytes += static_cast<double>(im.data.size());
        bag.writeImage("/" + serial + "/color/image_raw" + (s.compressed_color ? "/compressed" : ""), im, rec);
      }}});
      order.insert({rec + 200'000, {serial, [&, depthStamp, serial, cam, i, rec] {
        const cv::Mat d = depthFor(dbases[static_cast<std::size_t>(cam)], cam, i);
        BagImage im;
        if (s.depth_float) {
          cv::Mat m;
          d.convertTo(m, CV_32FC1, 1e-3);
          m.setTo(std::numeric_limits<float>::quiet_NaN(), d == 0);
          im = rawImage(depthStamp, m, "32FC1");
        } else {
          im = rawImage(depthStamp, d, "16UC1");
        }
        truth.bytes += static_cast<double>(im.data.size());
        bag.writeImage("/" + serial + "/aligned_depth_to_color/image_raw", im, rec + 200'000);
      }}});
    }
  }
  const cv::Mat pvBase = s.hololens ? textured(s.pv_width, s.pv_height, 99) : cv::Mat();
  if (s.hololens) {
    const std::int64_t pvPeriod = static_cast<std::int64_t>(1e9 / s.pv_fps);
    for (int i = 0; kStart + i * pvPeriod < kStart + messages * period; ++i) {
      const auto stamp = kStart + 3'000'000 + i * pvPeriod + static_cast<std::int64_t>(jitter(rng));
      truth.pv_stamps.push_back(stamp);
      const auto rec = stamp + static_cast<std::int64_t>(latency(rng)) + 20'000'000;  // over Wi-Fi
      order.insert({rec, {"pv", [&, stamp, i, rec] {
        BagImage im = jpegImage(stamp, colorFor(pvBase, i));
        truth.bytes += static_cast<double>(im.data.size());
        bag.writeImage("/hololens/pv/image_raw/compressed", im, rec);
      }}});
    }
    const std::int64_t posePeriod = static_cast<std::int64_t>(1e9 / s.pose_hz);
    // Poses from a little before the first image to a little after the last.
    for (std::int64_t t = kStart - 2 * posePeriod; t < kStart + messages * period + 2 * posePeriod; t += posePeriod) {
      const auto stamp = t + static_cast<std::int64_t>(jitter(rng) * 0.25);
      TimedPose p = rigHeadPose(stamp, s.seed);
      truth.poses.push_back(p);
      order.insert({stamp + 15'000'000, {"pose", [&, p, stamp] {
        BagPose bp{p.stamp_ns, p.q.x(), p.q.y(), p.q.z(), p.q.w(), p.t.x(), p.t.y(), p.t.z()};
        bag.writePose("/hololens/pv/pose", bp, s.pose_as_transform, stamp + 15'000'000);
      }}});
    }
  }
  for (auto& [rec, job] : order) job.second();
  bag.close();
  return truth;
}

}  // namespace hocap::capture
