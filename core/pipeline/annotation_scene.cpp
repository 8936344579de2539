#include "pipeline/annotation_scene.h"

#include <algorithm>

#include "hands/mano_files.h"
#include "io/pose_tracks.h"
#include "io/annotation_files.h"
#include "io/sequence.h"
#include "pipeline/hand_joints.h"
#include "io/layout_paths.h"

namespace hocap::pipeline {
namespace {

void readObjects(const std::filesystem::path& path, AnnotationPoses& out, long K) {
  out.objects = io::readPoseTracks(path, static_cast<int>(K), out.num_frames).toOptional();
  out.sources.push_back(path);
}

void readHands(const std::filesystem::path& path, AnnotationPoses& out, const io::Sequence& seq) {
  const auto a = io::readPosesM(path, out.num_frames);
  const auto v = a.values<float>();
  for (int s = 0; s < 2; ++s) {
    if (!sideInSequence(seq, s)) continue;
    for (int f = 0; f < out.num_frames; ++f) {
      const float* p = v.data() + (static_cast<std::size_t>(s) * out.num_frames + f) * 51;
      // -1 everywhere marks an absent hand; a real pose is never exactly that.
      if (std::all_of(p, p + 51, [](float x) { return x == -1.0f; })) continue;
      hands::Pose51 pose;
      for (int i = 0; i < 51; ++i) pose[i] = p[i];
      if (pose.allFinite()) out.hands[static_cast<std::size_t>(s)][static_cast<std::size_t>(f)] = pose;
    }
  }
  out.sources.push_back(path);
}

}  // namespace

AnnotationPoses readPosesFiles(const io::Sequence& seq, const std::filesystem::path& posesO, const std::filesystem::path& posesM) {
  AnnotationPoses out;
  out.num_frames = seq.numFrames();
  const long K = static_cast<long>(seq.objects.size());
  out.objects.assign(static_cast<std::size_t>(K), std::vector<std::optional<Eigen::Isometry3d>>(static_cast<std::size_t>(out.num_frames)));
  for (auto& h : out.hands) h.assign(static_cast<std::size_t>(out.num_frames), std::nullopt);
  if (seq.betas.size() == 10) std::copy(seq.betas.begin(), seq.betas.end(), out.betas.begin());
  if (!posesO.empty() && std::filesystem::exists(posesO)) readObjects(posesO, out, K);
  if (!posesM.empty() && std::filesystem::exists(posesM)) readHands(posesM, out, seq);
  return out;
}

AnnotationPoses readAnnotationPoses(const StageContext& ctx, PoseSource source) {
  const auto pick = [&](const char* joint, const char* separate) {
    if (source == PoseSource::JointOrSeparate)
      if (const auto p = ctx.input(joint); std::filesystem::exists(p)) return p;
    return ctx.input(separate);
  };
  return readPosesFiles(*ctx.sequence, pick(io::paths::kJointObjectPoses, io::paths::kObjectTrackPoses),
                        pick(io::paths::kJointHandPoses, io::paths::kHandFitPoses));
}

AnnotationPoses readReviewedPoses(const io::Sequence& seq) {
  namespace fs = std::filesystem;
  const bool processed = fs::exists(seq.folder / io::paths::kJointObjectPoses) || fs::exists(seq.folder / io::paths::kObjectTrackPoses) ||
                         fs::exists(seq.folder / io::paths::kHandFitPoses);
  if (!processed && (fs::exists(seq.folder / io::paths::kPosesO) || fs::exists(seq.folder / io::paths::kPosesM)))
    return readPosesFiles(seq, seq.folder / io::paths::kPosesO, seq.folder / io::paths::kPosesM);
  StageContext ctx;
  ctx.sequence = &seq;
  ctx.root = seq.folder;
  return readAnnotationPoses(ctx);
}

SceneMeshes::SceneMeshes(const io::Sequence& seq, const std::filesystem::path& manoDir, std::vector<std::string>* skipped) {
  for (const auto& obj : seq.objects) {
    try {
      objects_.push_back(io::loadMesh(obj.cleaned_mesh));
      inputs_.push_back(obj.cleaned_mesh);
    } catch (const std::exception& e) {
      if (!skipped) throw;
      objects_.emplace_back();
      skipped->push_back(e.what());
    }
  }
  for (int s = 0; s < 2; ++s) {
    if (!sideInSequence(seq, s)) continue;
    const auto side = s == 0 ? hands::HandSide::Right : hands::HandSide::Left;
    try {
      inputs_.push_back(hands::findManoModel(side, manoDir, seq.dataset_root));
      mano_[static_cast<std::size_t>(s)] = hands::loadManoModelFor(side, manoDir, seq.dataset_root);
    } catch (const std::exception& e) {
      if (!skipped) throw;
      skipped->push_back(std::string(s == 0 ? "right" : "left") + " hand not shown: " + e.what());
      continue;
    }
    const auto& faces = mano_[static_cast<std::size_t>(s)]->faces;
    for (int i = 0; i < faces.rows(); ++i) handFaces_[static_cast<std::size_t>(s)].emplace_back(faces(i, 0), faces(i, 1), faces(i, 2));
  }
}

std::vector<Eigen::Vector3f> SceneMeshes::handVertices(const AnnotationPoses& poses, int side, int frame) const {
  std::vector<Eigen::Vector3f> out;
  const auto& pose = poses.hands[static_cast<std::size_t>(side)][static_cast<std::size_t>(frame)];
  if (!mano(side) || !pose) return out;
  const auto posed = hands::forward(*mano(side), *pose, poses.betas);
  out.reserve(static_cast<std::size_t>(posed.vertices.rows()));
  for (int v = 0; v < posed.vertices.rows(); ++v) out.push_back(posed.vertices.row(v).transpose().cast<float>());
  return out;
}

void SceneMeshes::draw(geometry::Rasterizer& r, const AnnotationPoses& poses, int frame) const {
  for (int k = 0; k < numObjects() && k < static_cast<int>(poses.objects.size()); ++k) {
    const auto& pose = poses.objects[static_cast<std::size_t>(k)][static_cast<std::size_t>(frame)];
    if (!pose) continue;
    geometry::RenderMesh m;
    m.vertices = &objects_[static_cast<std::size_t>(k)].vertices;
    m.faces = &objects_[static_cast<std::size_t>(k)].faces;
    m.world_from_object = *pose;
    m.label = static_cast<std::uint8_t>(k + 1);
    r.draw(m);
  }
  for (int s = 0; s < 2; ++s) {
    const auto vertices = handVertices(poses, s, frame);
    if (vertices.empty()) continue;
    geometry::RenderMesh m;
    m.vertices = &vertices;
    m.faces = &handFaces_[static_cast<std::size_t>(s)];
    m.label = static_cast<std::uint8_t>(5 + s);
    r.draw(m);
  }
}

}  // namespace hocap::pipeline
