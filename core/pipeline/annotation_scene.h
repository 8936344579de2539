#pragma once
// The annotated scene of a sequence at one stage of the pipeline: every object's pose and both
// hands' MANO poses per frame, read from the stage results, and the meshes to draw them with.
// The joint, hololens and labels stages all look at the same scene: the labels are drawn from
// it, the HoloLens pose is aligned to it, the joint stage refines it.
#include <Eigen/Geometry>
#include <array>
#include <filesystem>
#include <optional>
#include <vector>

#include "geometry/rasterizer.h"
#include "hands/mano_fitter.h"
#include "io/mesh_io.h"
#include "pipeline/stage.h"

namespace hocap::pipeline {

struct AnnotationPoses {
  int num_frames = 0;
  // [object k][frame]: world_from_object, empty where the file says unset (-1).
  std::vector<std::vector<std::optional<Eigen::Isometry3d>>> objects;
  // [side: 0 right, 1 left][frame]: MANO's 51 values, empty where absent (-1).
  std::array<std::vector<std::optional<hands::Pose51>>, 2> hands;
  std::array<double, 10> betas{};
  std::vector<std::filesystem::path> sources;  // the files read, for run.json
};

// Where the poses come from: the joint refinement's results if there are some, else the
// separate object and hand results (object-track, hand-fit); a file that is missing leaves its
// part empty (all frames unset). Throws io::FormatError for a file of the wrong shape.
enum class PoseSource { JointOrSeparate, Separate };
AnnotationPoses readAnnotationPoses(const StageContext& ctx, PoseSource source = PoseSource::JointOrSeparate);
// The poses of two given files, poses_o-shaped and poses_m-shaped; a path that is empty or
// missing leaves its part unset (the evaluation reads each stage's files this way).
AnnotationPoses readPosesFiles(const io::Sequence& seq, const std::filesystem::path& posesO, const std::filesystem::path& posesM);

// The poses a reviewer sees of a recording: the pipeline's own results when it has run there
// (joint, else object-track and hand-fit), else the annotations a HO-Cap release ships at the
// recording's root (poses_o.npy, poses_m.npy). Throws io::FormatError as readPosesFiles does.
AnnotationPoses readReviewedPoses(const io::Sequence& seq);

// The meshes of the scene: each object's cleaned mesh (the optimised one) and the MANO models
// of the sides the sequence has. Label values as in label files: objects 1..K in object_ids
// order, 5 right hand, 6 left hand.
class SceneMeshes {
 public:
  // Throws for a mesh or MANO model that cannot be read; with `skipped`, a viewer's choice,
  // such a part is left out (an empty object mesh, no hand model for that side) and its reason
  // appended there, so a dataset without MANO files still shows its objects.
  SceneMeshes(const io::Sequence& seq, const std::filesystem::path& manoDir, std::vector<std::string>* skipped = nullptr);

  // Draws frame `frame` of `poses` into `r` (which the caller clears).
  void draw(geometry::Rasterizer& r, const AnnotationPoses& poses, int frame) const;
  const io::TriangleMesh& object(int k) const { return objects_[static_cast<std::size_t>(k)]; }
  int numObjects() const { return static_cast<int>(objects_.size()); }
  const hands::ManoModel* mano(int side) const { return mano_[static_cast<std::size_t>(side)] ? &*mano_[static_cast<std::size_t>(side)] : nullptr; }
  // The posed MANO vertices of one side at one frame (empty if the side or frame has no pose).
  std::vector<Eigen::Vector3f> handVertices(const AnnotationPoses& poses, int side, int frame) const;
  const std::vector<Eigen::Vector3i>& handFaces(int side) const { return handFaces_[static_cast<std::size_t>(side)]; }
  std::vector<std::filesystem::path> inputs() const { return inputs_; }

 private:
  std::vector<io::TriangleMesh> objects_;
  std::array<std::optional<hands::ManoModel>, 2> mano_;
  std::array<std::vector<Eigen::Vector3i>, 2> handFaces_;
  std::vector<std::filesystem::path> inputs_;
};

}  // namespace hocap::pipeline
