#include "pipeline/hand_joints.h"

#include <algorithm>
#include <cmath>

#include "io/format_error.h"
#include "io/npy.h"

namespace hocap::pipeline {

bool sideInSequence(const io::Sequence& seq, int side) {
  const auto& sides = seq.meta.mano_sides;
  return sides.empty() || std::find(sides.begin(), sides.end(), kHandSides[side]) != sides.end();
}

bool TriangulatedJoints::present(int side, int frame, int joint) const {
  const std::size_t at = ((static_cast<std::size_t>(side) * frames + frame) * 21 + joint) * 3;
  return values[at] != -1 && std::isfinite(values[at]) && std::isfinite(values[at + 1]) && std::isfinite(values[at + 2]);
}

int TriangulatedJoints::targets(int side, int frame, std::array<Eigen::Vector3d, 21>& points, std::array<double, 21>& weights) const {
  int known = 0;
  for (int j = 0; j < 21; ++j) {
    const std::size_t at = ((static_cast<std::size_t>(side) * frames + frame) * 21 + j) * 3;
    points[static_cast<std::size_t>(j)] = Eigen::Vector3d(values[at], values[at + 1], values[at + 2]);
    weights[static_cast<std::size_t>(j)] = present(side, frame, j) ? 1 : 0;
    known += present(side, frame, j);
  }
  return known;
}

TriangulatedJoints readTriangulatedJoints(const std::filesystem::path& path, int frames) {
  if (!std::filesystem::exists(path)) throw io::FormatError(path, "no triangulated joints: run the hand-triangulate stage first");
  const auto array = io::readNpy(path);
  if (array.shape != std::vector<std::size_t>{2, static_cast<std::size_t>(frames), 21, 3})
    throw io::FormatError(path, "shape " + array.shapeString() + ", expected (2, " + std::to_string(frames) + ", 21, 3)");
  return {frames, array.asDoubles()};
}

}  // namespace hocap::pipeline
