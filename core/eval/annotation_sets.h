#pragma once
// The annotation sets an evaluation compares: the pipeline's three stages of the paper's table
// (Initial: the fused per-view object estimates and the keypoint-only hand fit; SDF-refined:
// object-track and hand-fit; Jointly refined), a released or final set at a folder's root, and
// the synthetic ground truth. Each is the poses per frame plus the hands' 21 joints (world m).
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/annotation_scene.h"

namespace hocap::eval {

using HandJoints = std::array<Eigen::Vector3d, 21>;

struct AnnotationSet {
  std::string name;
  bool present = false;  // at least one of its files exists
  pipeline::AnnotationPoses poses;
  // [side 0 right, 1 left][frame]
  std::array<std::vector<std::optional<HandJoints>>, 2> joints;
  std::vector<std::filesystem::path> files;  // the ones read
};

enum class PipelineStage { Initial, Sdf, Joint };
inline constexpr std::array<PipelineStage, 3> kPipelineStages{PipelineStage::Initial, PipelineStage::Sdf, PipelineStage::Joint};
const char* stageKey(PipelineStage stage);    // "initial", "sdf", "joint" (the eval JSON's keys)
const char* stageLabel(PipelineStage stage);  // "Initial", "SDF-refined", "Jointly refined"

// `root` is where the stage results are (the sequence folder or its --workspace). Hand joints
// come from MANO's forward kinematics of each pose with the subject's betas, as the stages and
// the labels compute them; `scene` holds the MANO models.
AnnotationSet readStageSet(const io::Sequence& seq, const std::filesystem::path& root, PipelineStage stage,
                           const pipeline::SceneMeshes& scene);
// poses_o.npy and poses_m.npy at `folder`'s root (a released annotation, or ours after `labels`).
AnnotationSet readRootSet(const io::Sequence& seq, const std::filesystem::path& folder, const pipeline::SceneMeshes& scene);
// <seq>/ground_truth/ (hocap synth); the joints from hand_joints_3d.npy. Not present when the
// folder is missing; throws io::FormatError for a file of the wrong shape.
AnnotationSet readGroundTruthSet(const io::Sequence& seq);

}  // namespace hocap::eval
