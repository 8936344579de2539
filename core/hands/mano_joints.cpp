#include "hands/mano_joints.h"

namespace hocap::hands {

ManoJointsModel makeManoJointsModel(const ManoModel& model, const std::array<double, 10>& betas) {
  ManoJointsModel m;
  m.parents = model.parents;
  m.components = model.handsComponents;
  m.mean = model.handsMean;
  const Eigen::Map<const Eigen::Matrix<double, kManoShapes, 1>> b(betas.data());
  // T(beta) = T + S beta (MANO eq. 2); J(beta) = J_regressor T(beta).
  auto shapedVertex = [&](int v) {
    Eigen::Vector3d x = model.vTemplate.row(v).transpose();
    for (int axis = 0; axis < 3; ++axis) x[axis] += model.shapeDirs.row(3 * v + axis).dot(b);
    return x;
  };
  for (int j = 0; j < kManoJoints; ++j) m.restJoints[static_cast<std::size_t>(j)].setZero();
  for (int v = 0; v < kManoVertices; ++v) {
    bool used = false;
    for (int j = 0; j < kManoJoints; ++j) used = used || model.jRegressor(j, v) != 0.0;
    if (!used) continue;
    const Eigen::Vector3d x = shapedVertex(v);
    for (int j = 0; j < kManoJoints; ++j) m.restJoints[static_cast<std::size_t>(j)] += model.jRegressor(j, v) * x;
  }
  const auto tips = manoFingertipVertices(model.side);
  for (int t = 0; t < 5; ++t) {
    const int v = tips[static_cast<std::size_t>(t)];
    m.restTips[static_cast<std::size_t>(t)] = shapedVertex(v);
    for (int axis = 0; axis < 3; ++axis) m.tipPoseDirs.row(3 * t + axis) = model.poseDirs.row(3 * v + axis);
    m.tipWeights.row(t) = model.weights.row(v);
  }
  return m;
}

}  // namespace hocap::hands
