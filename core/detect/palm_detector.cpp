#include "detect/palm_detector.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "io/format_error.h"

namespace hocap::detect {
namespace {

float iou(const cv::Rect2f& a, const cv::Rect2f& b) {
  const float inter = (a & b).area();
  const float uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.f;
}

}  // namespace

std::vector<cv::Point2f> ssdAnchorCentres(int inputSize, const std::vector<int>& strides) {
  std::vector<cv::Point2f> out;
  for (std::size_t layer = 0; layer < strides.size();) {
    std::size_t last = layer;
    while (last < strides.size() && strides[last] == strides[layer]) ++last;
    // Aspect ratio 1 plus the interpolated scale: two anchors per layer of the group.
    const int perCell = 2 * static_cast<int>(last - layer);
    const int grid = (inputSize + strides[layer] - 1) / strides[layer];
    const float g = static_cast<float>(grid);
    for (int y = 0; y < grid; ++y)
      for (int x = 0; x < grid; ++x)
        for (int k = 0; k < perCell; ++k) out.emplace_back((static_cast<float>(x) + 0.5f) / g, (static_cast<float>(y) + 0.5f) / g);
    layer = last;
  }
  return out;
}

// Box outputs: 4 box coordinates then 7 keypoints (x, y) per anchor.
constexpr int kPalmCoords = 4 + 2 * 7;

PalmDetector::PalmDetector(const TfliteModel& model) : net_(buildTfliteNet(model)) {
  auto fail = [&](const std::string& what) { throw io::FormatError(net_.file, "palm model: " + what); };
  if (net_.inputShape.size() != 4 || net_.outputShapes.size() != 2) fail("unexpected inputs or outputs");
  size_ = net_.inputShape[1];
  if (size_ < 16 || size_ > 4096) fail("input of " + std::to_string(size_) + " pixels");
  anchors_ = ssdAnchorCentres(size_, {8, 16, 16, 16});
  const auto& boxes = net_.outputShapes[0];
  if (boxes.size() != 3 || boxes[2] < kPalmCoords) fail("box output is not [1, boxes, >= 18 coordinates]");
  if (static_cast<int>(anchors_.size()) != boxes[1])
    fail(std::to_string(boxes[1]) + " boxes, expected " + std::to_string(anchors_.size()));
}

std::vector<PalmDetection> PalmDetector::detect(const cv::Mat& rgb) {
  // Letterbox into a centred square, as MediaPipe's keep_aspect_ratio does (zero border).
  const float side = static_cast<float>(std::max(rgb.cols, rgb.rows));
  const cv::Point2f offset((side - static_cast<float>(rgb.cols)) / 2, (side - static_cast<float>(rgb.rows)) / 2);
  const float s = static_cast<float>(size_) / side;
  const cv::Matx23f toInput(s, 0, offset.x * s, 0, s, offset.y * s);
  cv::Mat input;
  cv::warpAffine(rgb, input, toInput, cv::Size(size_, size_), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  net_.net.setInput(cv::dnn::blobFromImage(input, 1.0 / 255.0), "input");  // values in [0, 1]
  std::vector<cv::Mat> outs;
  net_.net.forward(outs, std::vector<cv::String>(net_.outputNames.begin(), net_.outputNames.end()));
  const int coords = net_.outputShapes[0][2];
  // What the net computed, not what the model declared, is what is read below.
  if (outs.size() != 2 || outs[0].total() < anchors_.size() * static_cast<std::size_t>(coords) || outs[1].total() < anchors_.size())
    throw io::FormatError(net_.file, "palm model: its outputs are smaller than its declared shapes");
  const float* boxes = outs[0].ptr<float>();
  const float* scores = outs[1].ptr<float>();

  // Decode: offsets in input pixels relative to the anchor centre (anchor size 1).
  std::vector<PalmDetection> candidates;
  const float logitMin = std::log(minScore / (1 - minScore));
  for (std::size_t i = 0; i < anchors_.size(); ++i) {
    const float logit = std::clamp(scores[i], -100.f, 100.f);
    if (logit < logitMin) continue;
    const float* r = boxes + i * static_cast<std::size_t>(coords);
    const float S = static_cast<float>(size_);
    const cv::Point2f a = anchors_[i];
    const float cx = r[0] / S + a.x, cy = r[1] / S + a.y, w = r[2] / S, h = r[3] / S;
    PalmDetection d;
    d.score = 1.f / (1.f + std::exp(-logit));
    // Back from the unit square of the network input to image pixels.
    auto toImage = [&](float x, float y) { return cv::Point2f(x * side - offset.x, y * side - offset.y); };
    const cv::Point2f tl = toImage(cx - w / 2, cy - h / 2);
    d.box = cv::Rect2f(tl.x, tl.y, w * side, h * side);
    for (int k = 0; k < 7; ++k) d.keypoints[static_cast<std::size_t>(k)] = toImage(r[4 + 2 * k] / S + a.x, r[5 + 2 * k] / S + a.y);
    candidates.push_back(d);
  }
  std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) { return a.score > b.score; });

  // Weighted NMS (MediaPipe's WEIGHTED): each kept detection is the score-weighted mean of
  // the detections overlapping the best remaining one.
  std::vector<PalmDetection> kept;
  std::vector<bool> used(candidates.size(), false);
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (used[i]) continue;
    PalmDetection merged = candidates[i];
    float total = 0, x = 0, y = 0, w = 0, h = 0;
    std::array<cv::Point2f, 7> kp{};
    for (std::size_t j = i; j < candidates.size(); ++j) {
      if (used[j] || iou(candidates[i].box, candidates[j].box) <= nmsOverlap) continue;
      used[j] = true;
      const auto& c = candidates[j];
      total += c.score;
      x += c.score * c.box.x, y += c.score * c.box.y, w += c.score * c.box.width, h += c.score * c.box.height;
      for (std::size_t k = 0; k < 7; ++k) kp[k] += c.score * c.keypoints[k];
    }
    merged.box = cv::Rect2f(x / total, y / total, w / total, h / total);
    for (std::size_t k = 0; k < 7; ++k) merged.keypoints[k] = kp[k] / total;
    kept.push_back(merged);
  }
  return kept;
}

}  // namespace hocap::detect
