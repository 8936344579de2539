#include "detect/prompt_segmenter.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace hocap::detect {
namespace {

constexpr int kBins = 16;  // per Lab channel
constexpr int kHist = kBins * kBins * kBins;

int binOf(const cv::Vec3b& lab) { return (lab[0] / 16) * kBins * kBins + (lab[1] / 16) * kBins + lab[2] / 16; }

std::vector<float> histogram(const cv::Mat& lab, const cv::Mat& mask) {
  std::vector<float> h(kHist, 0.f);
  double n = 0;
  for (int y = 0; y < lab.rows; ++y)
    for (int x = 0; x < lab.cols; ++x)
      if (mask.at<std::uint8_t>(y, x)) ++h[static_cast<std::size_t>(binOf(lab.at<cv::Vec3b>(y, x)))], ++n;
  // Laplace smoothing: an unseen colour is unlikely, not impossible.
  for (auto& v : h) v = static_cast<float>((v + 0.5) / (n + 0.5 * kHist));
  return h;
}

void blend(std::vector<float>& into, const std::vector<float>& fresh, float rate) {
  if (into.empty()) into = fresh;
  else
    for (std::size_t i = 0; i < into.size(); ++i) into[i] = (1 - rate) * into[i] + rate * fresh[i];
}

}  // namespace

struct PromptSegmenter::Frame {
  cv::Mat gray, lab, depth;  // depth CV_16U mm
  cv::Mat z;                 // CV_32F camera-frame depth in m (0 invalid)
  cv::Mat above;             // CV_8U: a valid point standing on the table top
};

std::vector<Eigen::Vector2d> carryClicks(const std::vector<Eigen::Vector2d>& clicks, const cv::Mat& clickedDepthMm,
                                         const geometry::PinholeCamera& clickedCamera, const cv::Mat& depthMm,
                                         const geometry::PinholeCamera& camera) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& c : clicks) {
    // The click's depth: the nearest valid pixel within 4 px (clicks land near edges too).
    double z = 0;
    for (int r = 0; r <= 4 && z == 0; ++r)
      for (int dy = -r; dy <= r && z == 0; ++dy)
        for (int dx = -r; dx <= r && z == 0; ++dx) {
          const int u = static_cast<int>(std::lround(c.x())) + dx, v = static_cast<int>(std::lround(c.y())) + dy;
          if (u >= 0 && v >= 0 && u < clickedDepthMm.cols && v < clickedDepthMm.rows) z = clickedDepthMm.at<std::uint16_t>(v, u) / 1000.0;
        }
    if (z == 0) continue;
    const auto p = camera.projectWorld(clickedCamera.unprojectWorld(c.x(), c.y(), z));
    if (!p || p->x() < 0 || p->y() < 0 || p->x() >= depthMm.cols || p->y() >= depthMm.rows) continue;
    const double seen = depthMm.at<std::uint16_t>(static_cast<int>(p->y()), static_cast<int>(p->x())) / 1000.0;
    if (seen > 0 && seen < p->z() - 0.015) continue;  // something stands in front of it here
    out.emplace_back(p->head<2>());
  }
  return out;
}

PromptSegmenter::PromptSegmenter(geometry::PinholeCamera camera, int numObjects, SegmenterParams params)
    : camera_(std::move(camera)), K_(numObjects), params_(params), objectColour_(static_cast<std::size_t>(numObjects)) {}

PromptSegmenter::Frame PromptSegmenter::makeFrame(const cv::Mat& bgr, const cv::Mat& depthMm) const {
  Frame fr;
  cv::cvtColor(bgr, fr.gray, cv::COLOR_BGR2GRAY);
  cv::cvtColor(bgr, fr.lab, cv::COLOR_BGR2Lab);
  fr.depth = depthMm;
  fr.z = cv::Mat::zeros(depthMm.size(), CV_32F);
  fr.above = cv::Mat::zeros(depthMm.size(), CV_8U);
  const Eigen::Matrix3d Kinv = camera_.K.inverse();
  for (int y = 0; y < depthMm.rows; ++y)
    for (int x = 0; x < depthMm.cols; ++x) {
      const double z = depthMm.at<std::uint16_t>(y, x) / 1000.0;
      if (z <= 0) continue;
      fr.z.at<float>(y, x) = static_cast<float>(z);
      const Eigen::Vector3d w = camera_.world_from_cam * (z * (Kinv * Eigen::Vector3d(x, y, 1)));
      if (w.z() > *tableZ_ + params_.table_clearance_m) fr.above.at<std::uint8_t>(y, x) = 1;
    }
  return fr;
}

cv::Mat PromptSegmenter::start(const cv::Mat& bgr, const cv::Mat& depthMm, const std::vector<std::vector<Eigen::Vector2d>>& seeds) {
  // The table top: the most common world height of the view's points (2 mm bins).
  {
    std::vector<int> bins(200, 0);
    const Eigen::Matrix3d Kinv = camera_.K.inverse();
    for (int y = 0; y < depthMm.rows; y += 2)
      for (int x = 0; x < depthMm.cols; x += 2) {
        const double z = depthMm.at<std::uint16_t>(y, x) / 1000.0;
        if (z <= 0) continue;
        const Eigen::Vector3d w = camera_.world_from_cam * (z * (Kinv * Eigen::Vector3d(x, y, 1)));
        const int b = static_cast<int>(std::floor((w.z() + 0.1) / 0.002));
        if (b >= 0 && b < 200) ++bins[static_cast<std::size_t>(b)];
      }
    const auto peak = std::max_element(bins.begin(), bins.end()) - bins.begin();
    tableZ_ = (static_cast<double>(peak) + 0.5) * 0.002 - 0.1;
  }
  const Frame fr = makeFrame(bgr, depthMm);
  std::vector<cv::Mat> seedMasks;
  std::vector<cv::Rect> rois;
  for (int k = 0; k < K_; ++k) {
    cv::Mat m = cv::Mat::zeros(depthMm.size(), CV_8U);
    if (k < static_cast<int>(seeds.size()))
      for (const auto& s : seeds[static_cast<std::size_t>(k)]) cv::circle(m, cv::Point(static_cast<int>(s.x()), static_cast<int>(s.y())), 3, 1, -1);
    seedMasks.push_back(m & fr.above);
    rois.emplace_back(0, 0, depthMm.cols, depthMm.rows);
  }
  cv::Mat labels = segment(fr, seedMasks, rois);
  learnColours(fr, labels);
  lastGray_ = fr.gray;
  lastLabels_ = labels;
  return labels;
}

cv::Mat PromptSegmenter::next(const cv::Mat& bgr, const cv::Mat& depthMm) {
  const Frame fr = makeFrame(bgr, depthMm);
  // The last masks moved by the optical flow (backward: where each pixel came from), computed
  // only around them.
  const cv::Rect image(0, 0, depthMm.cols, depthMm.rows);
  cv::Rect around;
  std::vector<cv::Rect> boxes(static_cast<std::size_t>(K_));
  for (int k = 0; k < K_; ++k) {
    std::vector<cv::Point> pts;
    cv::findNonZero(lastLabels_ == k + 1, pts);
    if (pts.empty()) continue;
    boxes[static_cast<std::size_t>(k)] = cv::boundingRect(pts);
    around = around.area() ? (around | boxes[static_cast<std::size_t>(k)]) : boxes[static_cast<std::size_t>(k)];
  }
  cv::Mat moved = cv::Mat::zeros(depthMm.size(), CV_8U);
  if (around.area()) {
    const int m = params_.roi_margin_px;
    const cv::Rect roi = cv::Rect(around.x - m, around.y - m, around.width + 2 * m, around.height + 2 * m) & image;
    cv::Mat flow;
    cv::calcOpticalFlowFarneback(fr.gray(roi), lastGray_(roi), flow, 0.5, 3, 15, 3, 5, 1.2, 0);
    cv::Mat mapX(roi.size(), CV_32F), mapY(roi.size(), CV_32F);
    for (int y = 0; y < roi.height; ++y)
      for (int x = 0; x < roi.width; ++x) {
        const auto f = flow.at<cv::Vec2f>(y, x);
        mapX.at<float>(y, x) = static_cast<float>(x + roi.x) + f[0];
        mapY.at<float>(y, x) = static_cast<float>(y + roi.y) + f[1];
      }
    cv::Mat warped;
    cv::remap(lastLabels_, warped, mapX, mapY, cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
    warped.copyTo(moved(roi));
  }
  std::vector<cv::Mat> seedMasks;
  std::vector<cv::Rect> rois;
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * params_.seed_erosion_px + 1, 2 * params_.seed_erosion_px + 1));
  for (int k = 0; k < K_; ++k) {
    const cv::Mat above255 = fr.above * 255;
    cv::Mat m = moved == k + 1, core;  // 0 / 255
    cv::erode(m, core, kernel);
    core &= above255;
    if (cv::countNonZero(core) == 0) core = m & above255;
    seedMasks.push_back(core / 255);
    const cv::Rect b = boxes[static_cast<std::size_t>(k)];
    const int mg = params_.roi_margin_px;
    rois.push_back(b.area() ? (cv::Rect(b.x - mg, b.y - mg, b.width + 2 * mg, b.height + 2 * mg) & image) : cv::Rect());
  }
  cv::Mat labels = segment(fr, seedMasks, rois);
  learnColours(fr, labels);
  lastGray_ = fr.gray;
  lastLabels_ = labels;
  return labels;
}

cv::Mat PromptSegmenter::segment(const Frame& fr, const std::vector<cv::Mat>& seedMasks, const std::vector<cv::Rect>& rois) {
  const int W = fr.depth.cols, H = fr.depth.rows;
  cv::Mat labels = cv::Mat::zeros(H, W, CV_8U);
  cv::Mat score = cv::Mat::zeros(H, W, CV_32F);  // the colour ratio of the label a pixel got
  const bool haveColours = !otherColour_.empty();
  const auto ratio = [&](int k, int x, int y) {
    if (!haveColours || objectColour_[static_cast<std::size_t>(k)].empty()) return 1.0f;
    const auto b = static_cast<std::size_t>(binOf(fr.lab.at<cv::Vec3b>(y, x)));
    const float po = objectColour_[static_cast<std::size_t>(k)][b], pn = otherColour_[b];
    return po / (po + pn);
  };
  const auto thr = static_cast<float>(params_.min_object_likelihood_ratio);
  for (int k = 0; k < K_; ++k) {
    const cv::Rect roi = rois[static_cast<std::size_t>(k)];
    if (roi.area() == 0) continue;
    cv::Mat grown = cv::Mat::zeros(H, W, CV_8U);
    std::deque<cv::Point> queue;
    for (int y = roi.y; y < roi.y + roi.height; ++y)
      for (int x = roi.x; x < roi.x + roi.width; ++x)
        if (seedMasks[static_cast<std::size_t>(k)].at<std::uint8_t>(y, x)) grown.at<std::uint8_t>(y, x) = 1, queue.emplace_back(x, y);
    // Growth over the table-top points, through neighbours continuous in depth and coloured
    // more like this object than like the rest (hands, arms).
    while (!queue.empty()) {
      const cv::Point p = queue.front();
      queue.pop_front();
      const float zp = fr.z.at<float>(p);
      for (const cv::Point d : {cv::Point(1, 0), cv::Point(-1, 0), cv::Point(0, 1), cv::Point(0, -1)}) {
        const cv::Point q = p + d;
        if (!roi.contains(q) || grown.at<std::uint8_t>(q) || !fr.above.at<std::uint8_t>(q)) continue;
        const float zq = fr.z.at<float>(q);
        if (std::abs(zq - zp) > params_.depth_step_m + 0.01 * zp) continue;
        if (ratio(k, q.x, q.y) < thr) continue;
        grown.at<std::uint8_t>(q) = 1;
        queue.push_back(q);
      }
    }
    // Depth holes at the object's edges take the label of an adjacent pixel if coloured so.
    cv::Mat near;
    cv::dilate(grown, near, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
    for (int y = roi.y; y < roi.y + roi.height; ++y)
      for (int x = roi.x; x < roi.x + roi.width; ++x) {
        const bool hole = fr.depth.at<std::uint16_t>(y, x) == 0 && near.at<std::uint8_t>(y, x);
        if (!grown.at<std::uint8_t>(y, x) && !(hole && ratio(k, x, y) >= thr)) continue;
        const float r = ratio(k, x, y);
        auto& l = labels.at<std::uint8_t>(y, x);
        if (l == 0 || r > score.at<float>(y, x)) l = static_cast<std::uint8_t>(k + 1), score.at<float>(y, x) = r;
      }
  }
  return labels;
}

void PromptSegmenter::learnColours(const Frame& fr, const cv::Mat& labels) {
  // Slowly: a few wrong pixels of one frame must not teach the object the hand's colour.
  constexpr float kRate = 0.1f;
  for (int k = 0; k < K_; ++k) {
    const cv::Mat m = labels == k + 1;
    if (cv::countNonZero(m) < 30) continue;
    cv::Mat core;
    cv::erode(m, core, cv::Mat());
    blend(objectColour_[static_cast<std::size_t>(k)], histogram(fr.lab, core), objectColour_[static_cast<std::size_t>(k)].empty() ? 1.f : kRate);
  }
  // Everything else on the table top, away from the objects' rims: a rim pixel lost once must
  // not become "other" and lose the object more of its rim in the next frame.
  cv::Mat nearObjects;
  cv::dilate(labels > 0, nearObjects, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(15, 15)));
  const cv::Mat other = (nearObjects == 0) & (fr.above * 255);
  if (cv::countNonZero(other) >= 30) blend(otherColour_, histogram(fr.lab, other), otherColour_.empty() ? 1.f : kRate);
}

}  // namespace hocap::detect
