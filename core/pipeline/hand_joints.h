#pragma once
// What the MANO stages (hand-fit, hand-calibrate) read from hand-triangulate: the smoothed
// joints, (2, N, 21, 3) world metres, -1 where nothing is known; and which hands a sequence has.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <vector>

#include "io/sequence.h"
#include "io/layout_paths.h"

namespace hocap::pipeline {

inline constexpr const char* kHandSides[2] = {"right", "left"};  // row 0, row 1 everywhere
inline constexpr const char* kTriangulatedJointsFile = io::paths::kTriangulatedJointsFile;

// The sides in meta's mano_sides (both when it names none).
bool sideInSequence(const io::Sequence& seq, int side);

struct TriangulatedJoints {
  int frames = 0;
  std::vector<double> values;

  bool present(int side, int frame, int joint) const;
  // One hand in one frame as ManoFitter takes it: weight 1 for a known joint, 0 for a missing
  // or non-finite one. Returns the number of known joints.
  int targets(int side, int frame, std::array<Eigen::Vector3d, 21>& points, std::array<double, 21>& weights) const;
};

// Throws io::FormatError naming the file when it is missing (run hand-triangulate first) or
// not (2, frames, 21, 3).
TriangulatedJoints readTriangulatedJoints(const std::filesystem::path& path, int frames);

}  // namespace hocap::pipeline
