#include "synth/simulated_detectors.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

namespace hocap::synth {
namespace {

Eigen::Matrix3d randomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  return q.normalized().toRotationMatrix();
}

Eigen::Vector3d randomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
}

}  // namespace

cv::Mat simulateSam2Mask(const cv::Mat& labels, int numObjects, const DetectorModel& m, bool bad, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0, 1);
  std::uniform_int_distribution<int> jitter(-m.mask_jitter_px, m.mask_jitter_px);
  cv::Mat out = cv::Mat::zeros(labels.size(), CV_8UC1);
  for (int k = 1; k <= numObjects; ++k) {
    cv::Mat mask = labels == k;
    if (uni(rng) < (bad ? 0.5 : m.mask_drop)) continue;
    const int j = bad ? 6 : jitter(rng);
    if (j != 0) {
      const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * std::abs(j) + 1, 2 * std::abs(j) + 1});
      if (j > 0) cv::dilate(mask, mask, kernel);
      else cv::erode(mask, mask, kernel);
    }
    if (bad) {  // a tracker that drifted: the mask slides off the object
      const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 15, 0, 1, -8);
      cv::warpAffine(mask, mask, shift, mask.size(), cv::INTER_NEAREST);
    }
    out.setTo(k, mask);
  }
  return out;
}

std::optional<Eigen::Isometry3d> simulateObjectPose(const Eigen::Isometry3d& camFromObject, int visiblePixels, const DetectorModel& m,
                                                     bool bad, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0, 1);
  std::normal_distribution<double> g(0, 1);
  if (visiblePixels < m.pose_min_pixels || uni(rng) < m.pose_fail) return std::nullopt;
  Eigen::Isometry3d p = camFromObject;
  if (uni(rng) < (bad ? 0.6 : m.pose_outlier)) {
    p.linear() = randomRotation(rng) * p.linear();
    p.translation() += m.pose_outlier_offset_m * randomUnit(rng);
    return p;
  }
  const double angle = m.pose_rot_sigma_deg * M_PI / 180 * g(rng);
  p.linear() = Eigen::AngleAxisd(angle, randomUnit(rng)).toRotationMatrix() * p.linear();
  // Camera frame: x, y across the optical axis, z along it (depth is the weak direction).
  p.translation() += Eigen::Vector3d(m.pose_trans_sigma_mm * g(rng), m.pose_trans_sigma_mm * g(rng), m.pose_depth_sigma_mm * g(rng)) * 1e-3;
  return p;
}

std::array<std::array<std::array<std::int64_t, 2>, 21>, 2> simulateHandmarks(const Keypoints2d& truth, const Visibility& visible,
                                                                             const std::array<bool, 2>& present, int width, int height,
                                                                             const DetectorModel& m, bool bad, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0, 1);
  std::normal_distribution<double> g(0, 1);
  std::array<std::array<std::array<std::int64_t, 2>, 21>, 2> out;
  for (auto& hand : out)
    for (auto& j : hand) j = {-1, -1};
  const double sigma = bad ? 15.0 : m.kp_sigma_px;
  for (int h = 0; h < 2; ++h) {
    if (!present[static_cast<std::size_t>(h)]) continue;
    int seen = 0;
    for (bool v : visible[static_cast<std::size_t>(h)]) seen += v;
    if (seen < m.kp_min_visible * 21 || (bad && uni(rng) < 0.5)) continue;
    // MediaPipe places every joint of a detected hand, hidden ones included (it guesses them).
    for (int j = 0; j < 21; ++j) {
      Eigen::Vector2d p = truth[static_cast<std::size_t>(h)][static_cast<std::size_t>(j)] + sigma * Eigen::Vector2d(g(rng), g(rng));
      if (uni(rng) < m.kp_outlier) p += m.kp_outlier_px * Eigen::Vector2d(g(rng), g(rng)).normalized();
      if (p.x() < 0 || p.y() < 0 || p.x() > width - 1 || p.y() > height - 1) continue;
      out[static_cast<std::size_t>(h)][static_cast<std::size_t>(j)] = {std::lround(p.x()), std::lround(p.y())};
    }
  }
  if (uni(rng) < m.kp_swap) std::swap(out[0], out[1]);
  return out;
}

Eigen::Isometry3d jitterPose(const Eigen::Isometry3d& pose, double metres, double degrees, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, 1);
  Eigen::Isometry3d p = pose;
  p.linear() = Eigen::AngleAxisd(degrees * M_PI / 180 * g(rng), randomUnit(rng)).toRotationMatrix() * p.linear();
  p.translation() += metres * Eigen::Vector3d(g(rng), g(rng), g(rng));
  return p;
}

}  // namespace hocap::synth
