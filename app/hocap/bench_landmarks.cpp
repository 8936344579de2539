#include "concurrency/parallel_for.h"
#include "bench_landmarks.h"

#include <atomic>
#include <chrono>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <thread>

#include "bench_entry.h"
#include "detect/hand_landmarker.h"

namespace hocap::cli {

std::vector<nlohmann::json> benchLandmarks() {
  const char* photo = "/usr/share/doc/opencv-doc/opencv4/html/handSrc.jpg";
  cv::Mat image = cv::imread(photo, cv::IMREAD_COLOR);
  if (image.empty()) throw std::runtime_error(std::string(photo) + ": missing (the setup script installs opencv-doc)");
  cv::resize(image, image, cv::Size(640, 480));
  constexpr int kViews = 8, kFrames = 4;
  using Clock = std::chrono::steady_clock;
  // Warm-up: the first run of a net allocates its buffers.
  detect::HandLandmarker one;
  one.detect(image);

  auto start = Clock::now();
  int baselineHands = 0;
  for (int i = 0; i < kViews * kFrames; ++i) baselineHands += static_cast<int>(one.detect(image).size());
  const double baseline = kFrames / std::chrono::duration<double>(Clock::now() - start).count();

  const int threads = static_cast<int>(std::max(1u, std::min(static_cast<unsigned>(kViews), std::thread::hardware_concurrency())));
  std::vector<detect::HandLandmarker> landmarkers(static_cast<std::size_t>(threads));
  for (auto& l : landmarkers) l.detect(image);
  std::atomic<int> hands{0};
  start = Clock::now();
  concurrency::parallelFor(kViews * kFrames, threads,
                           [&](int, int slot) { hands += static_cast<int>(landmarkers[static_cast<std::size_t>(slot)].detect(image).size()); });
  const double ours = kFrames / std::chrono::duration<double>(Clock::now() - start).count();
  return {benchEntry("hand-landmarks", "frames/s (8 views)", ours, "one detector, images one after another", baseline,
                     "MediaPipe Hands (palm + landmarks, full models) in OpenCV dnn on handSrc.jpg at 640x480, " + std::to_string(threads) +
                         " threads; hands found " + std::to_string(hands.load()) + " (baseline " + std::to_string(baselineHands) + ") of " +
                         std::to_string(kViews * kFrames) + " images",
                     false)};
}

}  // namespace hocap::cli
