#pragma once
// JointRefiner: the paper's joint hand-object refinement of one frame. All objects and hands of
// the frame in one Ceres problem: the object SDF terms on each object's segmented points
// (eq. 3), the hand SDF terms on the isolated hand points against the posed MANO surface
// (eq. 7), lambda3 ||theta||^2 on the PCA pose (eq. 4), smoothness of object poses and of the
// hands' global rotation and translation against the previous frame, every pose tied to its
// input, and an interpenetration term: the SDF of each object at the hand vertices that lie
// inside it. The paper only lists the terms; the interpenetration term is what makes a joint
// solve differ from two separate ones.
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hands/mano_fitter.h"
#include "sdf/sdf_grid.h"

namespace hocap::joint {

struct JointParams {
  // Data terms, each a mean squared distance in mm^2 times its weight.
  double object_sdf = 10.0;  // as the hands': objects are tracked to a fraction of a mm, so they should not give way to the hands
  double hand_surface = 10.0;  // as hand-fit's surface pass (FitParams::surface)
  double pose_prior = 1e-3;    // lambda3 on the 45 PCA values
  // Ties to the stage inputs (object-track, hand-fit): per rad^2 of rotation and mm^2 of
  // translation; for a hand's PCA values per unit^2.
  double tie_rotation = 100.0;
  double tie_translation = 0.1;
  double tie_pca = 10.0;  // a PCA unit bends whole fingers: without points a hand would rather curl than lift
  // Smoothness against the previous frame's refined poses (objects; hands' global part).
  double smooth_rotation = 10.0;
  double smooth_translation = 0.01;
  // Per hand vertex inside an object, on its depth in mm^2: a sum, not a mean, so that a few
  // vertices deep inside still count next to thousands of surface points.
  double penetration = 1.0;
  double penetration_band_m = 0.01;  // vertices nearer an object's surface than this are candidates
  double object_band_m = 0.01;       // object points farther from the surface are left out
  double huber_m = 0.004;            // IRLS weights beyond (both data terms)
  double surface_max_distance_m = 0.02;
  int max_points = 1500;             // per hand; more are thinned evenly
  // Per object: object-track's whole cloud. Thinned to 1500 points, the objects' own SDF
  // minimum was noisier than object-track's (0.25 against 0.14 deg median on the synthetic
  // world) and the joint stage made them worse; with the same points it is the same minimum,
  // and only the hands move it.
  int max_object_points = 40000;
  double max_hand_shift_m = 0.02;    // a hand vertex moved farther: the hand keeps its input
  double max_object_sdf_increase_m = 0.001;  // an object's rms SDF residual grew more: it keeps its input
  // Per held joint (an annotator's fix, HandInput::held_joints), on its distance in mm^2: next
  // to the surface term's mean (weight 10) a held joint 1 mm off weighs as much as the whole
  // surface 3 mm off, so the fix stays while the rest of the hand settles around it.
  double held_joint = 100.0;
  int rounds = 3;                    // re-matchings of points and candidate vertices
  int iterations = 5;                // LM iterations per round
};

struct ObjectInput {
  std::string id;
  const sdf::SdfGrid* grid = nullptr;      // baked once per mesh, object frame
  Eigen::Isometry3d world_from_object;     // the input (object-track)
  std::optional<Eigen::Isometry3d> previous;  // the previous frame's refined pose
  std::vector<Eigen::Vector3f> points;     // segmented fused points, world
  bool held = false;                       // an annotator's pose: kept exactly, the hands fit around it
};

struct HandInput {
  int side = 0;                          // 0 right, 1 left
  const hands::ManoModel* model = nullptr;
  std::array<double, 10> betas{};
  hands::Pose51 pose;                    // the input (hand-fit)
  std::optional<hands::Pose51> previous; // the previous frame's refined pose
  std::vector<Eigen::Vector3f> points;   // isolated hand points, world
  std::vector<std::pair<int, Eigen::Vector3d>> held_joints;  // (MediaPipe joint, world): an annotator's fixes
};

struct JointResult {
  bool ok = false;
  std::string reason;
  std::vector<Eigen::Isometry3d> objects;   // in input order
  std::vector<hands::Pose51> hands;         // in input order
  // Per hand: the deepest of its vertices inside any object (m, 0 if none), before and after.
  std::vector<double> penetration_before_m, penetration_after_m;
  std::vector<double> object_rms_sdf_m, hand_rms_surface_m;
  std::vector<bool> hand_kept_input;  // per hand: moved past max_hand_shift_m, input kept
  std::vector<bool> object_kept_input;  // per object: its residual grew past max_object_sdf_increase_m
  int iterations = 0;
};

class JointRefiner {
 public:
  explicit JointRefiner(JointParams params = {}) : params_(params) {}
  JointResult refine(const std::vector<ObjectInput>& objects, const std::vector<HandInput>& hands) const;
  const JointParams& params() const { return params_; }

 private:
  JointParams params_;
};

// The loss one round of JointRefiner::refine() minimises (the same terms, weights and
// matching), at the poses it holds: for running other optimisers on exactly that loss
// (`hocap bench`'s first-order baseline). rematch() chooses band points, surface matches and
// interpenetration candidates anew at the current poses, as refine() does once per round.
class JointLoss {
 public:
  // Throws std::invalid_argument where refine() would return a reason.
  JointLoss(const JointParams& params, const std::vector<ObjectInput>& objects, const std::vector<HandInput>& hands);
  ~JointLoss();
  JointLoss(const JointLoss&) = delete;
  JointLoss& operator=(const JointLoss&) = delete;

  void rematch();
  // 6 per object (rotation in the quaternion manifold's tangent, then translation), then 51 per hand.
  int tangentSize() const;
  // Ceres' cost (1/2 sum r^2) and, if asked, its gradient in that order and tangent space.
  double evaluate(std::vector<double>* gradient);
  // x <- x [+] delta: quaternions through their manifold, the rest added.
  void step(const std::vector<double>& delta);
  std::vector<Eigen::Isometry3d> objects() const;
  std::vector<hands::Pose51> hands() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The deepest point of `vertices` (world) inside any of the objects (m; 0 if none is inside).
// Unsigned grids (open meshes) have no inside and never count.
double penetrationDepth(const std::vector<Eigen::Vector3d>& vertices, const std::vector<const sdf::SdfGrid*>& grids,
                        const std::vector<Eigen::Isometry3d>& worldFromObject);

}  // namespace hocap::joint
