// `hocap hands IMAGE [--json]`: MediaPipe Hands on one image (palm detection, then 21
// landmarks per hand), to check the models and see what the hand-detect stage would find.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "detect/hand_landmarker.h"
#include "io/format_error.h"
#include "io/image_io.h"

namespace hocap::cli {
namespace {

struct HandsOptions {
  std::string image;
  std::string modelDir;
  int maxHands = 2;
  bool json = false;
};

// MediaPipe's joint order.
const char* const kJointNames[21] = {"wrist", "thumb_cmc", "thumb_mcp", "thumb_ip", "thumb_tip", "index_mcp", "index_pip",
                                     "index_dip", "index_tip", "middle_mcp", "middle_pip", "middle_dip", "middle_tip", "ring_mcp",
                                     "ring_pip", "ring_dip", "ring_tip", "little_mcp", "little_pip", "little_dip", "little_tip"};

int runHands(const HandsOptions& opt) {
  if (!std::filesystem::is_regular_file(opt.image)) {
    std::cerr << "hocap hands: " << opt.image << ": no such file\n";
    return 2;
  }
  cv::Mat image;
  try {
    image = io::readColorImage(opt.image);
  } catch (const io::FormatError& e) {
    std::cerr << "hocap hands: " << e.what() << "\n";
    return 2;
  }
  detect::HandLandmarkerOptions options;
  options.modelDir = opt.modelDir;
  options.maxHands = opt.maxHands;
  detect::HandLandmarker landmarker(options);  // throws naming where it looked: exit 1
  const auto start = std::chrono::steady_clock::now();
  const auto hands = landmarker.detect(image);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  nlohmann::json out{{"image", opt.image}, {"width", image.cols}, {"height", image.rows}, {"model_dir", landmarker.modelDir().string()},
                     {"milliseconds", ms}, {"hands", nlohmann::json::array()}};
  for (const auto& h : hands) {
    nlohmann::json lm = nlohmann::json::array(), world = nlohmann::json::array();
    for (std::size_t j = 0; j < 21; ++j) {
      lm.push_back({h.landmarks[j].x, h.landmarks[j].y, h.landmarks[j].z});
      world.push_back({h.world[j].x, h.world[j].y, h.world[j].z});
    }
    out["hands"].push_back({{"handedness", h.handedness},
                            {"handedness_score", h.handednessScore},
                            {"presence", h.presence},
                            {"palm_score", h.palmScore},
                            {"landmarks", lm},
                            {"world_landmarks", world}});
  }
  if (opt.json) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::cout << opt.image << ": " << hands.size() << " hand" << (hands.size() == 1 ? "" : "s") << " (" << static_cast<int>(ms) << " ms)\n";
  for (const auto& h : hands) {
    std::cout << "  " << h.handedness << " (" << h.handednessScore << ")  presence " << h.presence << "  palm " << h.palmScore << "\n";
    for (std::size_t j = 0; j < 21; ++j)
      std::cout << "    " << j << " " << kJointNames[j] << "  " << h.landmarks[j].x << " " << h.landmarks[j].y << "\n";
  }
  return 0;
}

}  // namespace

CommandRunner addHandsCommand(CLI::App& app) {
  auto opt = std::make_shared<HandsOptions>();
  auto* cmd = app.add_subcommand("hands", "Find hands and their 21 MediaPipe landmarks in one image");
  cmd->add_option("IMAGE", opt->image, "a JPEG or PNG image")->required();
  cmd->add_flag("--json", opt->json, "print one JSON document on stdout (landmarks in pixels)");
  cmd->add_option("--model-dir", opt->modelDir,
                  "folder of npm @mediapipe/hands (default: $HOCAP_MEDIAPIPE_DIR, then "
                  "~/.cache/hocap-studio/mediapipe/node_modules/@mediapipe/hands)");
  cmd->add_option("--max-hands", opt->maxHands, "at most this many hands")->check(CLI::Range(1, 8));
  return [opt] { return runHands(*opt); };
}

}  // namespace hocap::cli
