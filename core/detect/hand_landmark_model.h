#pragma once
// MediaPipe's hand landmark model (hand_landmark_full.tflite) on one rotated crop: 21 joints,
// hand presence, handedness and world landmarks. The crop is a rotated square around the hand,
// its "up" along the wrist -> middle finger direction; landmarks come back in image pixels.
#include <array>
#include <opencv2/core.hpp>

#include "detect/tflite_net_builder.h"

namespace hocap::detect {

// A rotated square crop: centre and side in image pixels, rotation in radians (image axes,
// y down), as MediaPipe's NormalizedRect.
struct HandCrop {
  cv::Point2f centre;
  float side = 0;
  float rotation = 0;
};

struct HandLandmarkResult {
  std::array<cv::Point3f, 21> landmarks;  // x, y image pixels; z relative depth, pixel scale
  std::array<cv::Point3f, 21> world;  // metres, origin near the hand's centre
  float presence = 0;  // probability that the crop holds a hand
  // The model's handedness output: MediaPipe's score for its label "Left" (handedness.txt lists
  // Left, Right; binary classification gives the first label this score). MediaPipe's labels
  // assume a mirrored (selfie) image.
  float mediapipeLeftScore = 0;
};

class HandLandmarkModel {
 public:
  explicit HandLandmarkModel(const TfliteModel& model);
  HandLandmarkResult run(const cv::Mat& rgb, const HandCrop& crop);

 private:
  TfliteNet net_;
  int size_ = 224;
};

}  // namespace hocap::detect
