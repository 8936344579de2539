#pragma once
// What happens in a synthetic recording: objects rest on the table; hands reach for them one
// after another, pick them up, move them (handing them over when both hands take part) and put
// them down elsewhere, along minimum-jerk trajectories. The result is the ground truth of every
// frame: object poses (world_from_object) and MANO poses in HO-Cap's 51-vector layout.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hands/mano_model.h"
#include "synth/object_catalog.h"

namespace hocap::synth {

using Pose51 = Eigen::Matrix<double, 51, 1>;

// Recordings that are hard for object tracking (`hocap synth --hard-case`), all on object 0:
// fast-turn: while carried it tumbles and turns back (peaks of 8 deg per frame); thin: it is a
// plate 8 mm thick (the turn about its normal is seen only at its rim); occluded: for a third of
// its carry a hand-sized plate hides it from above; leave-view: its carry goes up out of every
// camera's view and comes back.
enum class HardCase { None, FastTurn, Thin, Occluded, LeaveView };
// Throws std::invalid_argument listing the names.
HardCase parseHardCase(const std::string& name);
std::string hardCaseName(HardCase c);

struct SceneFrame {
  std::vector<Eigen::Isometry3d> objects;      // world_from_object, in object order
  std::array<std::optional<Pose51>, 2> hands;  // 0 right, 1 left; empty: side not in the recording
  std::optional<Eigen::Isometry3d> occluder;   // world_from_occluder (HardCase::Occluded), see occluderMesh()
};

// The occluder of HardCase::Occluded: a plate of 20 x 20 x 2 cm, centred on its frame.
io::TriangleMesh occluderMesh();

struct ScriptOptions {
  int frames = 60;
  bool right = true;
  bool left = true;
  std::uint64_t seed = 1;
  HardCase hard_case = HardCase::None;
};

// models[0] right, models[1] left (nullptr where that side is absent); betas shared by both.
std::vector<SceneFrame> scriptScene(const std::vector<SynthObject>& objects,
                                    const std::array<const hands::ManoModel*, 2>& models,
                                    const std::array<double, 10>& betas, const ScriptOptions& options);

// A real hand never sinks into what it holds; the scripted grasps are only roughly placed and
// would, leaving ground truth no joint refinement could approach without losing accuracy.
// Moves each hand out of the objects until no vertex is deeper than `tolerance` (m).
void separateHandsFromObjects(std::vector<SceneFrame>& frames, const std::vector<SynthObject>& objects,
                              const std::array<const hands::ManoModel*, 2>& models, const std::array<double, 10>& betas,
                              double tolerance = 0.001);

}  // namespace hocap::synth
