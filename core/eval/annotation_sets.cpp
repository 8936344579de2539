#include "eval/annotation_sets.h"

#include "hands/mano_model.h"
#include "io/annotation_files.h"
#include "io/format_error.h"
#include "io/npy.h"
#include "io/layout_paths.h"

namespace hocap::eval {
namespace fs = std::filesystem;
namespace {

AnnotationSet fromFiles(const io::Sequence& seq, std::string name, const fs::path& posesO, const fs::path& posesM) {
  AnnotationSet out;
  out.name = std::move(name);
  out.poses = pipeline::readPosesFiles(seq, posesO, posesM);
  out.files = out.poses.sources;
  out.present = !out.files.empty();
  for (auto& j : out.joints) j.assign(static_cast<std::size_t>(seq.numFrames()), std::nullopt);
  return out;
}

void forwardJoints(AnnotationSet& set, const pipeline::SceneMeshes& scene) {
  for (int s = 0; s < 2; ++s) {
    const auto* mano = scene.mano(s);
    if (!mano) continue;
    for (std::size_t f = 0; f < set.joints[static_cast<std::size_t>(s)].size(); ++f) {
      const auto& pose = set.poses.hands[static_cast<std::size_t>(s)][f];
      if (!pose) continue;
      const auto out = hands::forward(*mano, *pose, set.poses.betas);
      HandJoints j;
      for (int i = 0; i < 21; ++i) j[static_cast<std::size_t>(i)] = out.joints21.row(i).transpose();
      set.joints[static_cast<std::size_t>(s)][f] = j;
    }
  }
}

}  // namespace

const char* stageKey(PipelineStage stage) {
  switch (stage) {
    case PipelineStage::Initial: return "initial";
    case PipelineStage::Sdf: return "sdf";
    case PipelineStage::Joint: return "joint";
  }
  return "";
}

const char* stageLabel(PipelineStage stage) {
  switch (stage) {
    case PipelineStage::Initial: return "Initial";
    case PipelineStage::Sdf: return "SDF-refined";
    case PipelineStage::Joint: return "Jointly refined";
  }
  return "";
}

AnnotationSet readStageSet(const io::Sequence& seq, const fs::path& root, PipelineStage stage, const pipeline::SceneMeshes& scene) {
  AnnotationSet out;
  switch (stage) {
    case PipelineStage::Initial:
      out = fromFiles(seq, stageKey(stage), root / io::paths::kFdMergedPoses, root / io::paths::kHandFitKeypointPoses);
      break;
    case PipelineStage::Sdf:
      out = fromFiles(seq, stageKey(stage), root / io::paths::kObjectTrackPoses, root / io::paths::kHandFitPoses);
      break;
    case PipelineStage::Joint:
      out = fromFiles(seq, stageKey(stage), root / io::paths::kJointObjectPoses, root / io::paths::kJointHandPoses);
      break;
  }
  forwardJoints(out, scene);
  return out;
}

AnnotationSet readRootSet(const io::Sequence& seq, const fs::path& folder, const pipeline::SceneMeshes& scene) {
  auto out = fromFiles(seq, folder.filename().string(), folder / io::paths::kPosesO, folder / io::paths::kPosesM);
  forwardJoints(out, scene);
  return out;
}

AnnotationSet readGroundTruthSet(const io::Sequence& seq) {
  const fs::path gt = seq.folder / io::paths::kGroundTruth;
  auto out = fromFiles(seq, "ground truth", gt / io::paths::kPosesO, gt / io::paths::kPosesM);
  const fs::path jointsFile = gt / "hand_joints_3d.npy";
  if (!fs::exists(jointsFile)) return out;
  const long N = seq.numFrames();
  const auto a = io::readNpy(jointsFile);
  if (a.shape != std::vector<std::size_t>{2, static_cast<std::size_t>(N), 21, 3})
    throw io::FormatError(jointsFile, "shape " + io::shapeText({a.shape.begin(), a.shape.end()}) + ", expected (2, " + std::to_string(N) + ", 21, 3)");
  const auto v = a.asDoubles();
  for (int s = 0; s < 2; ++s)
    for (long f = 0; f < N; ++f) {
      const double* p = v.data() + (static_cast<std::size_t>(s) * N + f) * 63;
      if (p[0] == -1.0 && p[1] == -1.0 && p[2] == -1.0) continue;
      HandJoints j;
      for (int i = 0; i < 21; ++i) j[static_cast<std::size_t>(i)] = Eigen::Vector3d(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
      out.joints[static_cast<std::size_t>(s)][static_cast<std::size_t>(f)] = j;
    }
  out.files.push_back(jointsFile);
  out.present = true;
  return out;
}

}  // namespace hocap::eval
