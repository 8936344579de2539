#pragma once
// MANO's forward pass, templated on the scalar so that Ceres can differentiate it (Jet).
// M(beta, theta) = W(T_P(beta, theta), J(beta), theta, weights) of the MANO paper (eq. 1-2):
// shape blend shapes, joints regressed from the shaped mesh, pose blend shapes from the
// flattened (R - I) of joints 1..15 ('lrotmin'), then linear blend skinning ('lbs').
#include <cmath>
#include <limits>

#include "hands/mano_model.h"

namespace hocap::hands {

// R = exp([w]x). Near zero the first-order form keeps the derivative finite for Jets.
template <typename T>
Eigen::Matrix<T, 3, 3> axisAngleToRotation(const T* w) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  Eigen::Matrix<T, 3, 3> R;
  const T theta2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
  if (theta2 > T(std::numeric_limits<double>::epsilon())) {
    const T theta = sqrt(theta2);
    const T kx = w[0] / theta, ky = w[1] / theta, kz = w[2] / theta;
    const T c = cos(theta), s = sin(theta), v = T(1) - c;
    R << c + kx * kx * v, kx * ky * v - kz * s, kx * kz * v + ky * s,
         ky * kx * v + kz * s, c + ky * ky * v, ky * kz * v - kx * s,
         kz * kx * v - ky * s, kz * ky * v + kx * s, c + kz * kz * v;
  } else {
    R << T(1), -w[2], w[1],
         w[2], T(1), -w[0],
         -w[1], w[0], T(1);
  }
  return R;
}

// pose51 -> the 16 joints' axis-angles (manopth's use_pca, flat_hand_mean false): the global
// one as given, the fingers' = coeffs . hands_components + hands_mean. `components` has the
// components as rows (45 x 45), `mean` 45 values.
template <typename T, typename Components, typename Mean>
void fullAxisAngles(const Components& components, const Mean& mean, const T* pose51, T* full) {
  for (int i = 0; i < 3; ++i) full[i] = pose51[i];
  for (int k = 0; k < 3 * (kManoJoints - 1); ++k) {
    T a = T(mean[k]);
    for (int c = 0; c < kManoPcaComponents; ++c) a += pose51[3 + c] * components(c, k);
    full[3 + k] = a;
  }
}

// pose51: global axis-angle [0:3], PCA coefficients [3:48], translation [48:51]; betas: 10.
template <typename T>
ManoOutputT<T> manoForward(const ManoModel& m, const T* pose51, const T* betas) {
  constexpr int V = kManoVertices, J = kManoJoints;
  using Mat3 = Eigen::Matrix<T, 3, 3>;
  using Vec3 = Eigen::Matrix<T, 3, 1>;

  // Axis-angle of all 16 joints: finger joints = coeffs . hands_components + hands_mean.
  T full[3 * J];
  fullAxisAngles(m.handsComponents, m.handsMean, pose51, full);
  Mat3 R[J];
  for (int j = 0; j < J; ++j) R[j] = axisAngleToRotation(full + 3 * j);

  // Shape blend shapes, then joints regressed from the shaped mesh.
  RowMatrixX3<T> shaped(V, 3);
  for (int r = 0; r < 3 * V; ++r) {
    T x = T(m.vTemplate(r / 3, r % 3));
    for (int b = 0; b < kManoShapes; ++b) x += m.shapeDirs(r, b) * betas[b];
    shaped(r / 3, r % 3) = x;
  }
  Vec3 Jrest[J];
  for (int j = 0; j < J; ++j) {
    Jrest[j].setZero();
    for (int v = 0; v < V; ++v) {
      const double w = m.jRegressor(j, v);
      if (w != 0.0) Jrest[j] += w * shaped.row(v).transpose();
    }
  }

  // Pose blend shapes from (R - I) of joints 1..15, row-major, joint by joint.
  T poseMap[kManoPoseBlends];
  for (int j = 1; j < J; ++j)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) poseMap[(j - 1) * 9 + a * 3 + b] = R[j](a, b) - T(a == b ? 1.0 : 0.0);
  RowMatrixX3<T> posed = shaped;
  for (int r = 0; r < 3 * V; ++r) {
    T x = posed(r / 3, r % 3);
    for (int p = 0; p < kManoPoseBlends; ++p) x += m.poseDirs(r, p) * poseMap[p];
    posed(r / 3, r % 3) = x;
  }

  // World transforms along the kinematic tree (parents precede children, checked at load).
  Mat3 Rg[J];
  Vec3 tg[J];
  for (int j = 0; j < J; ++j) {
    const int p = m.parents[static_cast<std::size_t>(j)];
    if (p < 0) {
      Rg[j] = R[j];
      tg[j] = Jrest[j];
    } else {
      Rg[j] = Rg[p] * R[j];
      tg[j] = Rg[p] * (Jrest[j] - Jrest[p]) + tg[p];
    }
  }
  const Vec3 trans(pose51[48], pose51[49], pose51[50]);

  ManoOutputT<T> out;
  out.joints16.resize(J, 3);
  for (int j = 0; j < J; ++j) out.joints16.row(j) = (tg[j] + trans).transpose();

  // Linear blend skinning with the rest-pose joints removed: A_j = G_j * [I | -J_j].
  Vec3 a[J];
  for (int j = 0; j < J; ++j) a[j] = tg[j] - Rg[j] * Jrest[j];
  out.vertices.resize(V, 3);
  for (int v = 0; v < V; ++v) {
    Mat3 Rb = Mat3::Zero();
    Vec3 ab = Vec3::Zero();
    for (int j = 0; j < J; ++j) {
      const double w = m.weights(v, j);
      if (w == 0.0) continue;
      Rb += w * Rg[j];
      ab += w * a[j];
    }
    out.vertices.row(v) = (Rb * posed.row(v).transpose() + ab + trans).transpose();
  }

  out.joints21.resize(kManoOutputJoints, 3);
  const auto tips = manoFingertipVertices(m.side);
  for (int i = 0; i < kManoOutputJoints; ++i) {
    const int k = kManoToMediaPipe[static_cast<std::size_t>(i)];
    out.joints21.row(i) = k < J ? out.joints16.row(k) : out.vertices.row(tips[static_cast<std::size_t>(k - J)]);
  }
  return out;
}

}  // namespace hocap::hands
