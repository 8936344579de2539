#pragma once
// The MediaPipe Hands pipeline on single images, on the CPU through OpenCV dnn: palm
// detection, a rotated crop per palm, then 21 landmarks with presence and handedness. The
// model files come from npm @mediapipe/hands (installed by packaging/setup.sh, never
// committed) and are looked up in: $HOCAP_MEDIAPIPE_DIR, then
// ~/.cache/hocap-studio/mediapipe/node_modules/@mediapipe/hands (the setup script's npm prefix;
// $XDG_CACHE_HOME replaces ~/.cache when set).
#include <array>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "detect/hand_landmark_model.h"

namespace hocap::detect {

struct DetectedHand {
  std::array<cv::Point3f, 21> landmarks;  // MediaPipe's joint order; x, y in image pixels
  std::array<cv::Point3f, 21> world;  // metres
  // The physical side for an unmirrored camera image ("right" or "left"), and its probability.
  // MediaPipe's own label assumes a mirrored (selfie) image and is the opposite one.
  std::string handedness;
  float handednessScore = 0;
  float presence = 0;
  float palmScore = 0;
  HandCrop crop;
};

struct HandLandmarkerOptions {
  std::filesystem::path modelDir;  // empty: the lookup above
  int maxHands = 2;
  float minPalmScore = 0.5f;
  float minPresence = 0.5f;
};

// Where the model files are looked for, in order (for error messages and --help).
std::vector<std::filesystem::path> mediapipeSearchDirs();
// The first of those holding the model files; throws std::runtime_error naming every place
// it looked (and the setup command) when none does.
std::filesystem::path findMediapipeDir();

class HandLandmarker {
 public:
  explicit HandLandmarker(const HandLandmarkerOptions& options = {});
  ~HandLandmarker();
  HandLandmarker(HandLandmarker&&) noexcept;
  HandLandmarker& operator=(HandLandmarker&&) noexcept;

  // `bgr`: an 8-bit colour image as OpenCV reads it. Hands sorted by palm score.
  std::vector<DetectedHand> detect(const cv::Mat& bgr);
  const std::filesystem::path& modelDir() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hocap::detect
