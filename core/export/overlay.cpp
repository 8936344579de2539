#include "export/overlay.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace hocap::exporting {
namespace {

// Per finger, so that a swapped finger shows: thumb, index, middle, ring, little (BGR).
const cv::Scalar kFingerColors[5] = {{0, 200, 255}, {0, 255, 0}, {255, 200, 0}, {255, 0, 200}, {0, 0, 255}};

int fingerOf(int joint) { return joint == 0 ? 0 : (joint - 1) / 4; }

// A pixel of the label's image in the drawn image: pixel centres stay pixel centres.
cv::Point2d scaled(double u, double v, double sx, double sy) { return {(u + 0.5) * sx - 0.5, (v + 0.5) * sy - 0.5}; }

cv::Point toPoint(const cv::Point2d& p) { return {static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))}; }

void outlinedText(cv::Mat& img, const std::string& text, cv::Point at, double scale, const cv::Scalar& color) {
  const int thick = std::max(1, static_cast<int>(std::lround(scale * 2)));
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), thick + 2, cv::LINE_AA);
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, color, thick, cv::LINE_AA);
}

}  // namespace

cv::Scalar labelColor(int value) {
  switch (value) {
    case 1: return {60, 180, 255};   // orange
    case 2: return {255, 120, 40};   // blue
    case 3: return {80, 220, 80};    // green
    case 4: return {200, 80, 220};   // purple
    case 5: return {40, 40, 230};    // right hand: red
    case 6: return {230, 230, 40};   // left hand: cyan
    default: {
      const unsigned h = static_cast<unsigned>(value) * 2654435761u;
      return {static_cast<double>(h & 255u), static_cast<double>((h >> 8) & 255u), static_cast<double>((h >> 16) & 255u)};
    }
  }
}

cv::Mat drawLabelOverlay(const cv::Mat& bgr, const io::LabelFrame& label) {
  CV_Assert(bgr.type() == CV_8UC3);
  cv::Mat out = bgr.clone();
  const cv::Mat& seg = label.seg_mask;
  const double sx = seg.empty() ? 1.0 : static_cast<double>(out.cols) / seg.cols;
  const double sy = seg.empty() ? 1.0 : static_cast<double>(out.rows) / seg.rows;
  // Widths in pixels of a 640x480 image, scaled with the drawn image (thumbnails, video tiles).
  const double unit = std::min(out.cols, out.rows) / 480.0;
  const auto px = [unit](double w) { return std::max(1, static_cast<int>(std::lround(w * unit))); };
  const int line = px(1.0), bone = px(1.5), radius = px(2.5);
  const double fontScale = std::clamp(0.45 * std::min(out.cols, out.rows) / 480.0, 0.3, 1.2);

  if (!seg.empty()) {
    cv::Mat mask;
    if (seg.size() == out.size()) mask = seg;
    else cv::resize(seg, mask, out.size(), 0, 0, cv::INTER_NEAREST);
    // Tint: 45 % label colour over the image where a label is.
    cv::Mat lut(1, 256, CV_8UC3, cv::Scalar(0, 0, 0));
    for (int v = 1; v < 256; ++v) {
      const cv::Scalar c = labelColor(v);
      lut.at<cv::Vec3b>(0, v) = cv::Vec3b(static_cast<uchar>(c[0]), static_cast<uchar>(c[1]), static_cast<uchar>(c[2]));
    }
    cv::Mat mask3, tint, blended;
    cv::cvtColor(mask, mask3, cv::COLOR_GRAY2BGR);
    cv::LUT(mask3, lut, tint);
    cv::addWeighted(out, 0.55, tint, 0.45, 0.0, blended);
    blended.copyTo(out, mask > 0);

    double lo = 0, hi = 0;
    cv::minMaxLoc(mask, &lo, &hi);
    for (int v = 1; v <= static_cast<int>(hi); ++v) {
      const cv::Mat one = mask == v;
      if (cv::countNonZero(one) == 0) continue;
      std::vector<std::vector<cv::Point>> contours;
      cv::findContours(one, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
      cv::drawContours(out, contours, -1, labelColor(v), line, cv::LINE_AA);
      // Objects: index (1-based, the seg_mask value) and class name at the mask's centre.
      if (v <= 4 && v <= static_cast<int>(label.obj_class_names.size())) {
        const cv::Moments m = cv::moments(one, true);
        if (m.m00 <= 0) continue;
        const cv::Point at(static_cast<int>(m.m10 / m.m00), static_cast<int>(m.m01 / m.m00));
        outlinedText(out, std::to_string(v) + " " + label.obj_class_names[static_cast<std::size_t>(v - 1)], at, fontScale, cv::Scalar(255, 255, 255));
      }
    }
  }

  // Hands: bones coloured per finger, joints in the side's colour; -1 joints are left out.
  for (int s = 0; s < 2; ++s) {
    const auto& joints = label.hand_joints_2d[static_cast<std::size_t>(s)];
    const auto present = [&](int j) { return joints[static_cast<std::size_t>(j)][0] >= 0 && joints[static_cast<std::size_t>(j)][1] >= 0; };
    const auto at = [&](int j) {
      const auto& p = joints[static_cast<std::size_t>(j)];
      return toPoint(scaled(static_cast<double>(p[0]), static_cast<double>(p[1]), sx, sy));
    };
    for (const auto& [a, b] : kHandBones)
      if (present(a) && present(b)) cv::line(out, at(a), at(b), kFingerColors[fingerOf(b)], bone, cv::LINE_AA);
    for (int j = 0; j < io::kNumHandJoints; ++j)
      if (present(j)) {
        cv::circle(out, at(j), radius, labelColor(5 + s), cv::FILLED, cv::LINE_AA);
        if (radius > 1) cv::circle(out, at(j), radius, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
      }
    if (present(0)) outlinedText(out, s == 0 ? "R" : "L", at(0) + cv::Point(radius * 2 + 2, radius * 2 + 2), fontScale, labelColor(5 + s));
  }
  return out;
}

cv::Mat cropAroundLabels(const cv::Mat& overlay, const cv::Mat& mask) {
  std::vector<cv::Point> labelled;
  if (!mask.empty()) cv::findNonZero(mask, labelled);
  if (labelled.empty()) return overlay;
  const int W = overlay.cols, H = overlay.rows;
  const cv::Rect box = cv::boundingRect(labelled);
  const int w = std::max(box.width * 3 / 2, W / 3), h = std::max(box.height * 3 / 2, H / 3);
  const int side = std::max(w, h * W / std::max(1, H));
  const int sideH = side * H / std::max(1, W);
  const cv::Point centre(box.x + box.width / 2, box.y + box.height / 2);
  cv::Rect crop(centre.x - side / 2, centre.y - sideH / 2, side, sideH);
  crop.x = std::clamp(crop.x, 0, std::max(0, W - crop.width));
  crop.y = std::clamp(crop.y, 0, std::max(0, H - crop.height));
  crop &= cv::Rect(0, 0, W, H);
  return overlay(crop).clone();
}

}  // namespace hocap::exporting
