#pragma once
// Manual fixes an annotator made, held by the stages as constraints when they run again:
// <seq>/processed/studio/constraints.json (the GUI writes it; `hocap run` reads the same file,
// so a CLI run with the same fixes gives the same results):
//   {"objects": {"<object_id>": [{"frame": 12, "world_from_object": [qx,qy,qz,qw, x,y,z]}]},
//    "hands": {"right|left": [{"frame": 40, "joint": 8, "world": [x,y,z]}]},
//    "swap_hands": [[A, B], ...]}
// object-track and joint keep a held pose exactly on its frame (the neighbours' smoothness
// terms pull towards it); hand-fit fits a held joint as a strong target on its frame, and joint
// keeps it there with a strong term of its own; a swap range
// exchanges the right and left triangulated hands of its frames (hand-triangulate's output,
// so every later stage sees it).
#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/frame_range.h"
#include "io/layout_paths.h"

namespace hocap::pipeline {

struct HeldObjectPose {
  int frame = 0;
  Eigen::Isometry3d world_from_object = Eigen::Isometry3d::Identity();
};
struct HeldHandJoint {
  int frame = 0;
  int joint = 0;  // MediaPipe order, 0..20
  Eigen::Vector3d world = Eigen::Vector3d::Zero();
};

struct Constraints {
  std::map<std::string, std::vector<HeldObjectPose>> objects;  // by object id
  std::map<std::string, std::vector<HeldHandJoint>> hands;     // "right", "left"
  std::vector<FrameRange> swap_hands;
  bool empty() const { return objects.empty() && hands.empty() && swap_hands.empty(); }
  bool swapped(int frame) const;
  // Object `id`'s held pose on `frame`: the last fix of that frame wins, as the GUI appends.
  std::optional<Eigen::Isometry3d> heldPose(const std::string& id, int frame) const;
  // The held joints of hand `side` ("right", "left") on `frame`; a joint held twice, the last.
  std::vector<HeldHandJoint> heldJoints(const std::string& side, int frame) const;
};

// Where the file is, relative to the sequence folder (StageContext::input resolves it).
inline const char* kConstraintsFile = io::paths::kConstraintsFile;

// A missing file is no constraints; a malformed one throws io::FormatError naming the file.
// With the recording's `numFrames` (>= 0), a fix on a frame it does not have is malformed too.
Constraints readConstraints(const std::filesystem::path& file, int numFrames = -1);
// The file's text for these constraints (equal texts: equal constraints).
std::string constraintsJson(const Constraints& c);
// Atomic (temp file + rename).
void writeConstraints(const std::filesystem::path& file, const Constraints& c);

}  // namespace hocap::pipeline
