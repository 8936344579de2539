#pragma once
// Where object-track starts each frame's solve, and which start it keeps. Tracking only from
// the previous frame carries one wrong frame into every later one; starting only from
// object-init's pose drags every frame toward that estimate's own error. So each frame is
// solved from several starts: where the last two frames say the object is going (constant
// velocity), the previous frame's result, and object-init's pose; the data term (the SDF
// score with the same points and cap for all) decides. When even the best start fits much
// worse than the frames before (the residual jumps: a lost track), a global search over
// rotations is one more start.
#include <Eigen/Geometry>
#include <functional>
#include <optional>
#include <vector>

#include "objects/object_symmetry.h"
#include "objects/sdf_tracker.h"

namespace hocap::objects {

// The codes object-track's quality.json writes per frame ("start"): lower is the more usual.
enum class TrackStart : int { Predicted = 0, Previous = 1, Initial = 2, Neighbours = 3, Search = 4 };
const char* trackStartName(TrackStart s);

// world_from_object at the next frame if the object keeps the motion between the two frames
// before it (one frame apart).
Eigen::Isometry3d predictConstantVelocity(const Eigen::Isometry3d& worldFromObjectBefore, const Eigen::Isometry3d& worldFromObjectPrevious);

struct TrackedFrame {
  TrackResult result;  // result.ok false: no start converged (result.reason says why)
  TrackStart start = TrackStart::Initial;
  double seen_through = 0;  // of the kept result (FrameStarts::seen_through)
  double judged = 0;        // result.score + seen_through * last band^2: what chose it
};

struct FrameStarts {
  std::optional<Eigen::Isometry3d> initial;         // object-init's pose of this frame
  std::optional<Eigen::Isometry3d> previous;        // the previous frame's result
  std::optional<Eigen::Isometry3d> before_previous;  // the one before (for the prediction)
  // Scores of the last frames' results: a result this many times worse than their median (and
  // an rms SDF over 2 mm) is a lost track, searched again.
  std::vector<double> recent_scores;  // their judged values
  double jump_factor = 4.0;
  // Visible-surface agreement: the share of the pose's surface that a camera sees past (the
  // stage measures it on the depth images); each such share counts as that share of points
  // at the score's cap. Empty: the SDF score alone.
  std::function<double(const Eigen::Isometry3d&)> seen_through;
  // No search on fewer points than this: a sliver of an object coming into view fits many
  // wrong poses well (the stage asks for a share of the most it has seen of the object).
  std::size_t min_search_points = 0;
};

// The smoothness reference a frame is tied to: the prediction when there is one, else the
// previous pose (a tie to the previous pose lags a turning object by a share of its motion).
std::optional<Eigen::Isometry3d> smoothnessReference(const FrameStarts& s);

// Solves from every start there is and keeps the best score. `grid` is the tracker's, for the
// global search on a jump.
TrackedFrame trackFromStarts(const SdfTracker& tracker, const sdf::SdfGrid& grid, const std::vector<Eigen::Vector3f>& cloud,
                             const FrameStarts& starts);

// Rotation (deg, up to the symmetry) and translation (m) between two poses.
struct PoseGap {
  double deg = 0, m = 0;
  bool beyond(double maxDeg, double maxM) const { return deg > maxDeg || m > maxM; }
};
// Between two world_from_object poses of one object, its symmetry taken into account.
PoseGap poseGap(const Eigen::Isometry3d& worldFromObjectA, const Eigen::Isometry3d& worldFromObjectB, const Symmetry& symmetry);

}  // namespace hocap::objects
