#pragma once
// MediaPipe's palm detector (palm_detection_full.tflite): an SSD over 2016 fixed anchors on a
// 192x192 letterboxed image, each giving a palm box and 7 palm keypoints (0 the wrist centre,
// 2 the middle finger's MCP), merged by weighted non-maximum suppression.
#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "detect/tflite_net_builder.h"

namespace hocap::detect {

struct PalmDetection {
  cv::Rect2f box;  // image pixels
  std::array<cv::Point2f, 7> keypoints;  // image pixels
  float score = 0;
};

class PalmDetector {
 public:
  explicit PalmDetector(const TfliteModel& model);
  // `rgb`: 8-bit, 3 channels, RGB order. Sorted by score, best first.
  std::vector<PalmDetection> detect(const cv::Mat& rgb);

  float minScore = 0.5f;  // MediaPipe's min_score_thresh
  float nmsOverlap = 0.3f;  // min_suppression_threshold (intersection over union)

 private:
  TfliteNet net_;
  int size_ = 192;
  std::vector<cv::Point2f> anchors_;  // centres in [0,1] of the network input
};

// The anchor centres of MediaPipe's SsdAnchorsCalculator for fixed-size anchors: layers that
// share a stride share a grid, two anchors per layer and cell.
std::vector<cv::Point2f> ssdAnchorCentres(int inputSize, const std::vector<int>& strides);

}  // namespace hocap::detect
