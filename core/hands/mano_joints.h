#pragma once
// MANO's 21 output joints alone, for the keypoint pass of the hand fit (HO-Cap eq. 7). With the
// betas fixed, the shaped template and the regressed rest joints J(beta) are constants, and the
// pose blend shapes only matter at the 5 fingertip vertices: so the joints cost 16 rotations,
// the kinematic chain and 5 skinned vertices instead of MANO's 778 (hands/mano_forward.h).
// Templated on the scalar so that Ceres can differentiate it (Jet).
#include <Eigen/Core>
#include <array>

#include "hands/mano_forward.h"
#include "hands/mano_model.h"

namespace hocap::hands {

// What the joints depend on, for one model and one set of betas.
struct ManoJointsModel {
  std::array<int, kManoJoints> parents{};
  Eigen::Matrix<double, kManoPcaComponents, kManoPcaComponents> components;  // rows, as handsComponents
  Eigen::Matrix<double, kManoPcaComponents, 1> mean;
  std::array<Eigen::Vector3d, kManoJoints> restJoints;  // J(beta)
  std::array<Eigen::Vector3d, 5> restTips;              // T(beta) at the fingertip vertices
  Eigen::Matrix<double, 15, kManoPoseBlends> tipPoseDirs;  // row 3 * tip + axis
  Eigen::Matrix<double, 5, kManoJoints> tipWeights;        // skinning weights of the tips
};

ManoJointsModel makeManoJointsModel(const ManoModel& model, const std::array<double, 10>& betas);

// joints21: 63 values, joint i at [3i, 3i+3), MediaPipe order as ManoOutput::joints21.
template <typename T>
void manoJoints(const ManoJointsModel& m, const T* pose51, T* joints21) {
  constexpr int J = kManoJoints;
  using Mat3 = Eigen::Matrix<T, 3, 3>;
  using Vec3 = Eigen::Matrix<T, 3, 1>;

  // Finger axis-angles from the PCA coefficients (manopth's use_pca, flat_hand_mean false).
  T full[3 * J];
  fullAxisAngles(m.components, m.mean, pose51, full);
  Mat3 R[J], Rg[J];
  Vec3 tg[J];
  for (int j = 0; j < J; ++j) {
    R[j] = axisAngleToRotation(full + 3 * j);
    const int p = m.parents[static_cast<std::size_t>(j)];
    const Eigen::Vector3d& rest = m.restJoints[static_cast<std::size_t>(j)];
    if (p < 0) {
      Rg[j] = R[j];
      tg[j] = rest.cast<T>();
    } else {
      Rg[j] = Rg[p] * R[j];
      tg[j] = Rg[p] * (rest - m.restJoints[static_cast<std::size_t>(p)]).cast<T>() + tg[p];
    }
  }
  const Vec3 trans(pose51[48], pose51[49], pose51[50]);

  // Fingertips: pose blend shapes, then linear blend skinning (MANO eq. 1-2), 5 vertices only.
  T poseMap[kManoPoseBlends];
  for (int j = 1; j < J; ++j)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) poseMap[(j - 1) * 9 + a * 3 + b] = R[j](a, b) - T(a == b ? 1.0 : 0.0);
  Vec3 tips[5];
  for (int t = 0; t < 5; ++t) {
    Vec3 x = m.restTips[static_cast<std::size_t>(t)].cast<T>();
    for (int axis = 0; axis < 3; ++axis)
      for (int p = 0; p < kManoPoseBlends; ++p) {
        const double d = m.tipPoseDirs(3 * t + axis, p);
        if (d != 0.0) x[axis] += d * poseMap[p];
      }
    Vec3 v = trans;
    for (int j = 0; j < J; ++j) {
      const double w = m.tipWeights(t, j);
      if (w == 0.0) continue;
      v += w * (Rg[j] * (x - m.restJoints[static_cast<std::size_t>(j)].cast<T>()) + tg[j]);
    }
    tips[t] = v;
  }

  for (int i = 0; i < kManoOutputJoints; ++i) {
    const int k = kManoToMediaPipe[static_cast<std::size_t>(i)];
    const Vec3 p = k < J ? Vec3(tg[k] + trans) : tips[k - J];
    for (int a = 0; a < 3; ++a) joints21[3 * i + a] = p[a];
  }
}

}  // namespace hocap::hands
