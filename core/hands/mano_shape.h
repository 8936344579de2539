#pragma once
// Shape calibration of a subject's hand (HO-Cap's supplementary material: the betas of each
// subject are fitted once, then fixed for every sequence). Per-frame pose fits (ManoFitter's
// surface pass with the mean shape), then rounds of one solve of the shared betas together with
// every frame's pose on all frames' keypoints and hand points, the points re-matched to the
// posed meshes between rounds.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "hands/mano_fitter.h"

namespace hocap::hands {

struct ShapeFrame {
  std::array<Eigen::Vector3d, 21> targets;
  std::array<double, 21> weights{};  // 0 = joint missing
  std::vector<Eigen::Vector3f> handPoints;
  Pose51 startPose = Pose51::Zero();
};

struct ShapeParams {
  FitParams fit;            // the per-frame pose fits
  double beta_prior = 1e-4; // on ||beta||^2, next to the frames' mean squared errors in mm^2: light
  int iterations_per_round = 10;  // LM iterations of each joint solve between re-matchings
};

struct ShapeCalibration {
  bool ok = false;
  std::string reason;
  std::array<double, 10> betas{};
  std::vector<Pose51> poses;             // per frame, with the final betas
  std::vector<double> joint_error_m;     // per frame, mean over its joints
  std::vector<double> surface_rms_m;     // per frame, over its matched points
  int iterations = 0;                    // rounds done
};

// iterations: rounds of re-matching and joint solving.
ShapeCalibration calibrateShape(const ManoModel& model, const std::vector<ShapeFrame>& frames, int iterations = 3,
                                const ShapeParams& params = {});

}  // namespace hocap::hands
