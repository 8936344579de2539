#pragma once
// ManoFitter: the paper's per-frame MANO fit (HO-Cap eq. 7 with the pose prior of eq. 4), with
// Ceres' Levenberg-Marquardt instead of the reference's thousands of Adam steps.
//  (a) fitKeypoints: the mean squared distance of MANO's 21 joints to the triangulated
//      keypoints, lambda2 ||theta_pca||^2, optionally a tie to the previous frame and the 2D
//      reprojection error of detected keypoints. Joints only (hands/mano_joints.h): fast.
//  (b) fitWithSurface: (a) plus the squared distance of the isolated hand points to the posed
//      MANO surface (the paper's SDF term), point-to-plane on re-matched closest triangles.
// Distances enter in millimetres, as manopth's output (the reference's losses and its reg weight
// of 1e-3 are in those units). Betas are fixed per fit; calibrateShape (hands/mano_shape.h) finds them.
#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "geometry/pinhole_camera.h"
#include "hands/mano_model.h"
#include "hands/mano_surface.h"

namespace hocap::hands {

using Pose51 = Eigen::Matrix<double, kManoPoseSize, 1>;

// A detected 2D keypoint: joint `joint` (MediaPipe order) seen at `pixel` by `camera`.
struct JointObservation2D {
  geometry::PinholeCamera camera;
  int joint = 0;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  double weight = 1;
};

struct FitParams {
  double pose_prior = 1e-3;      // lambda2 of eq. 4, next to the mean squared joint error in mm^2
  double smoothness = 1e-3;      // on ||pose - previous||^2: axis-angle, PCA, translation in mm
  double reprojection = 0.25;    // on the weighted mean squared reprojection error (px^2)
  // On the mean squared point-to-surface distance (mm^2), pass (b): the points are many and
  // precise next to 21 triangulated keypoints, so they weigh more.
  double surface = 10.0;
  // Pass (a): a warm start converges in a few steps (more only polish what the joints cannot
  // see, such as a finger's twist); a start moved rigidly gets max_iterations_far.
  int max_iterations = 10;
  int max_iterations_far = 50;
  double function_tolerance = 1e-5;  // LM stops when a step gains less (relative cost)
  int surface_rounds = 3;        // re-matchings of the hand points, pass (b)
  int surface_iterations = 4;    // LM iterations per round
  double surface_max_distance = 0.02;  // m: points farther from the posed mesh are left out
  double surface_huber = 0.005;        // m: beyond it a point's weight falls as 1/distance
  int max_surface_points = 3000;       // more are thinned evenly
  // A start whose joints are farther than this (mean, m) is first moved rigidly onto the
  // targets' palm (Kabsch), so a flat start with a rough translation finds the right basin.
  double rigid_start_threshold = 0.02;
  int min_joints = 4;
};

struct FitResult {
  bool ok = false;
  std::string reason;  // when !ok
  Pose51 pose51 = Pose51::Zero();
  double mean_joint_error_m = 0;  // over the joints of weight > 0
  double rms_surface_m = 0;       // pass (b): over the matched hand points
  int surface_points = 0;         // pass (b): matched in the last round
  int iterations = 0;
};

class ManoFitter {
 public:
  ManoFitter(const ManoModel& model, FitParams params = {});

  // Pass (a). weights[j] = 0 marks joint j missing (its target is not read).
  FitResult fitKeypoints(const std::array<Eigen::Vector3d, 21>& targets, const std::array<double, 21>& weights,
                         const Pose51& start, const std::array<double, 10>& betas,
                         const std::optional<Pose51>& previous = {},
                         const std::vector<JointObservation2D>& observations = {}) const;

  // Pass (b): handPoints are the isolated points of this hand (isolateHandPoints).
  FitResult fitWithSurface(const std::array<Eigen::Vector3d, 21>& targets, const std::array<double, 21>& weights,
                           const std::vector<Eigen::Vector3f>& handPoints, const Pose51& start,
                           const std::array<double, 10>& betas, const std::optional<Pose51>& previous = {},
                           const std::vector<JointObservation2D>& observations = {}) const;

  const ManoModel& model() const { return model_; }
  const FitParams& params() const { return params_; }

 private:
  const ManoModel& model_;
  FitParams params_;
  ManoSurfaceModel surface_;
};

}  // namespace hocap::hands
