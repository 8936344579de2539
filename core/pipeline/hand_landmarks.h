#pragma once
// MediaPipe's 2D hand landmarks as HO-Cap stores them: processed/hand_detection/
// mp_handmarks_results.npz, one key per RealSense serial, (2, N, 21, 2) pixels, row 0 the
// right hand, -1 for a missing joint. Float arrays are accepted too (the reference scripts'
// intermediate form), NaN then also meaning missing.
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "io/sequence.h"
#include "io/layout_paths.h"

namespace hocap::pipeline {

struct HandLandmarks {
  int frames = 0;
  // views[v] follows seq.realsense; empty when the archive has no key for that serial.
  // views[v][side][frame][joint]: the pixel, or nothing.
  std::vector<std::vector<std::vector<std::vector<std::optional<Eigen::Vector2d>>>>> views;
  std::vector<std::string> problems;  // keys missing or unusable, to report per view

  const std::optional<Eigen::Vector2d>& at(int view, int side, int frame, int joint) const {
    return views[static_cast<std::size_t>(view)][static_cast<std::size_t>(side)][static_cast<std::size_t>(frame)][static_cast<std::size_t>(joint)];
  }
  bool hasView(int view) const { return !views[static_cast<std::size_t>(view)].empty(); }
};

inline const char* kHandmarksFile = io::paths::kHandmarksFile;

// Throws io::FormatError naming the file when it cannot be read at all; a key of the wrong
// shape leaves that view out and is listed in `problems`.
HandLandmarks readHandLandmarks(const std::filesystem::path& path, const io::Sequence& seq);

}  // namespace hocap::pipeline
