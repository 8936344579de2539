#pragma once
// The temporal smoothing pass of the keypoint fit (the paper's pass (a) ends with one): each
// frame's pose is pulled towards the Gaussian-weighted mean of its neighbours' poses within a
// window, so that what the 21 joints cannot pin down (a finger's twist, the palm's roll) stops
// flickering from frame to frame while the joints keep the pose on the data.
#include <optional>
#include <vector>

#include "hands/mano_fitter.h"

namespace hocap::hands {

struct PoseWindow {
  int radius = 3;        // frames each side; 0 turns the pass off
  double sigma = 1.5;    // of the Gaussian weights, frames
};

// Per frame, the weighted mean pose of the fitted frames within the window that are connected
// to it without a missing frame between (a hand that left the view starts a new stretch).
// The global rotation is averaged as a rotation (unit quaternions, signs aligned), the PCA
// coefficients and the translation linearly. Frames without a pose stay empty.
std::vector<std::optional<Pose51>> windowMeanPoses(const std::vector<std::optional<Pose51>>& poses, const PoseWindow& window);

}  // namespace hocap::hands
