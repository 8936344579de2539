#include "detect/hand_landmarker.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>

#include "detect/palm_detector.h"

namespace hocap::detect {
namespace {

namespace fs = std::filesystem;
constexpr const char* kLandmarkFile = "hand_landmark_full.tflite";
constexpr const char* kPackedFile = "hands_solution_packed_assets.data";
constexpr const char* kLoaderFile = "hands_solution_packed_assets_loader.js";

bool holdsModels(const fs::path& dir) { return fs::is_regular_file(dir / kLandmarkFile) && fs::is_regular_file(dir / kPackedFile); }

// The palm detector is packed with other assets; the loader script lists each file's byte
// range as {"filename": ".../palm_detection_full.tflite", "start": A, "end": B}.
std::pair<std::size_t, std::size_t> palmModelRange(const fs::path& dir) {
  std::ifstream in(dir / kLoaderFile);
  std::stringstream text;
  text << in.rdbuf();
  const std::string js = text.str();
  const auto at = js.find("palm_detection_full.tflite");
  if (at != std::string::npos) {
    auto number = [&](const char* key) -> long long {
      const auto k = js.find(key, at);
      if (k == std::string::npos || k > at + 200) return -1;
      return std::atoll(js.c_str() + js.find_first_of("0123456789", k));
    };
    const long long start = number("\"start\""), end = number("\"end\"");
    if (start >= 0 && end > start) return {static_cast<std::size_t>(start), static_cast<std::size_t>(end - start)};
  }
  return {11, 2341291 - 11};  // the ranges of @mediapipe/hands 0.4.1675469240
}

float normalizeAngle(float a) {
  return a - 2 * static_cast<float>(M_PI) * std::floor((a + static_cast<float>(M_PI)) / (2 * static_cast<float>(M_PI)));
}

// MediaPipe's palm -> hand rectangle: rotate so the wrist -> middle-MCP keypoints point up,
// shift half a box towards the fingers, and grow the long side 2.6 times.
HandCrop cropFromPalm(const PalmDetection& palm) {
  const cv::Point2f wrist = palm.keypoints[0], middle = palm.keypoints[2];
  const float rotation = normalizeAngle(static_cast<float>(M_PI) / 2 - std::atan2(-(middle.y - wrist.y), middle.x - wrist.x));
  const float w = palm.box.width, h = palm.box.height, shiftY = -0.5f;
  HandCrop crop;
  crop.rotation = rotation;
  crop.centre = cv::Point2f(palm.box.x + w / 2 - h * shiftY * std::sin(rotation), palm.box.y + h / 2 + h * shiftY * std::cos(rotation));
  crop.side = std::max(w, h) * 2.6f;
  return crop;
}

// MediaPipe's landmarks -> hand rectangle (its tracking step), run once more on a still image
// because the palm box is coarse: rotation from the wrist to the middle of the index, middle and
// ring MCPs; the landmarks' box in that frame, shifted by -0.1 and grown twice.
HandCrop cropFromLandmarks(const std::array<cv::Point3f, 21>& lm) {
  const cv::Point2f wrist(lm[0].x, lm[0].y);
  const cv::Point2f mcp = (cv::Point2f(lm[5].x, lm[5].y) + cv::Point2f(lm[13].x, lm[13].y)) * 0.5f * 0.5f + cv::Point2f(lm[9].x, lm[9].y) * 0.5f;
  const float rotation = normalizeAngle(static_cast<float>(M_PI) / 2 - std::atan2(-(mcp.y - wrist.y), mcp.x - wrist.x));
  const float c = std::cos(rotation), s = std::sin(rotation);
  float minX = 1e9f, maxX = -1e9f, minY = 1e9f, maxY = -1e9f;
  for (const auto& p : lm) {
    // Into the rotated frame (inverse rotation).
    const float x = c * p.x + s * p.y, y = -s * p.x + c * p.y;
    minX = std::min(minX, x), maxX = std::max(maxX, x), minY = std::min(minY, y), maxY = std::max(maxY, y);
  }
  const float cx = (minX + maxX) / 2, cy = (minY + maxY) / 2, w = maxX - minX, h = maxY - minY;
  HandCrop crop;
  crop.rotation = rotation;
  const float shiftY = -0.1f;
  const float rx = cx, ry = cy + h * shiftY;  // the shift, still in the rotated frame
  crop.centre = cv::Point2f(c * rx - s * ry, s * rx + c * ry);
  crop.side = std::max(w, h) * 2.0f;
  return crop;
}

fs::path cacheHome() {
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return xdg;
  if (const char* home = std::getenv("HOME"); home && *home) return fs::path(home) / ".cache";
  return {};
}

}  // namespace

std::vector<fs::path> mediapipeSearchDirs() {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("HOCAP_MEDIAPIPE_DIR"); env && *env) {
    // Either the package folder itself or the npm prefix it was installed under.
    dirs.emplace_back(env);
    dirs.push_back(fs::path(env) / "node_modules/@mediapipe/hands");
  }
  if (const auto cache = cacheHome(); !cache.empty()) dirs.push_back(cache / "hocap-studio/mediapipe/node_modules/@mediapipe/hands");
  return dirs;
}

fs::path findMediapipeDir() {
  const auto dirs = mediapipeSearchDirs();
  for (const auto& d : dirs)
    if (holdsModels(d)) return d;
  std::string message = std::string("MediaPipe hand models (") + kLandmarkFile + ", " + kPackedFile + ") not found; looked in:";
  for (const auto& d : dirs) message += " " + d.string() + ";";
  message += " install them with packaging/setup.sh (npm @mediapipe/hands) or set HOCAP_MEDIAPIPE_DIR";
  throw std::runtime_error(message);
}

struct HandLandmarker::Impl {
  HandLandmarkerOptions options;
  fs::path dir;
  std::unique_ptr<PalmDetector> palm;
  std::unique_ptr<HandLandmarkModel> landmarks;
};

HandLandmarker::HandLandmarker(const HandLandmarkerOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  impl_->dir = options.modelDir.empty() ? findMediapipeDir() : options.modelDir;
  if (!holdsModels(impl_->dir))
    throw std::runtime_error("MediaPipe hand models not found in " + impl_->dir.string() + " (need " + kLandmarkFile + " and " + kPackedFile + ")");
  const auto [offset, size] = palmModelRange(impl_->dir);
  impl_->palm = std::make_unique<PalmDetector>(TfliteModel::load(impl_->dir / kPackedFile, offset, size));
  impl_->palm->minScore = options.minPalmScore;
  impl_->landmarks = std::make_unique<HandLandmarkModel>(TfliteModel::load(impl_->dir / kLandmarkFile));
}

HandLandmarker::~HandLandmarker() = default;
HandLandmarker::HandLandmarker(HandLandmarker&&) noexcept = default;
HandLandmarker& HandLandmarker::operator=(HandLandmarker&&) noexcept = default;

const fs::path& HandLandmarker::modelDir() const { return impl_->dir; }

std::vector<DetectedHand> HandLandmarker::detect(const cv::Mat& bgr) {
  if (bgr.empty() || bgr.depth() != CV_8U) throw std::invalid_argument("HandLandmarker: expected an 8-bit image");
  cv::Mat rgb;
  if (bgr.channels() == 1) cv::cvtColor(bgr, rgb, cv::COLOR_GRAY2RGB);
  else if (bgr.channels() == 4) cv::cvtColor(bgr, rgb, cv::COLOR_BGRA2RGB);
  else cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  std::vector<DetectedHand> hands;
  for (const auto& palm : impl_->palm->detect(rgb)) {
    if (static_cast<int>(hands.size()) >= impl_->options.maxHands) break;
    HandCrop crop = cropFromPalm(palm);
    HandLandmarkResult r = impl_->landmarks->run(rgb, crop);
    if (r.presence < impl_->options.minPresence) continue;
    // Refine once from the landmarks' own rectangle; keep it only if the hand is still there.
    const HandCrop refined = cropFromLandmarks(r.landmarks);
    HandLandmarkResult second = impl_->landmarks->run(rgb, refined);
    if (second.presence >= r.presence * 0.9f) r = second, crop = refined;
    DetectedHand h;
    h.landmarks = r.landmarks;
    h.world = r.world;
    h.presence = r.presence;
    h.palmScore = palm.score;
    // MediaPipe's "Left" is for a mirrored image: on an unmirrored camera image it is the right
    // hand (the palm-side left hand of handSrc.jpg scores 0.1).
    const bool right = r.mediapipeLeftScore > 0.5f;
    h.handedness = right ? "right" : "left";
    h.handednessScore = right ? r.mediapipeLeftScore : 1 - r.mediapipeLeftScore;
    h.crop = crop;
    hands.push_back(h);
  }
  return hands;
}

}  // namespace hocap::detect
