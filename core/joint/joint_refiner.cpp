// Ceres lives here and in few other files: its templates are heavy on a 2-core build machine.
#include "joint/joint_refiner.h"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <stdexcept>

#include "hands/mano_joints.h"
#include "hands/mano_surface.h"
#include "objects/sdf_points_cost.h"

namespace hocap::joint {
namespace {

using hands::Pose51;

// Rotation (2 vec(q_ref^-1 q), ~ the rotation vector for small angles; q and -q alike) and
// translation (mm) of an object pose from a reference, weighted: the tie to the input and the
// smoothness against the previous frame.
struct ObjectTie {
  Eigen::Quaterniond ref;
  Eigen::Vector3d refT;
  double wr, wt;
  template <typename T>
  bool operator()(const T* q, const T* t, T* r) const {
    // conj(ref) * q, q stored x, y, z, w.
    const T w = T(ref.w()) * q[3] + T(ref.x()) * q[0] + T(ref.y()) * q[1] + T(ref.z()) * q[2];
    const double s = (w < T(0)) ? -2.0 : 2.0;
    const T vx = T(ref.w()) * q[0] - q[3] * T(ref.x()) - (T(ref.y()) * q[2] - T(ref.z()) * q[1]);
    const T vy = T(ref.w()) * q[1] - q[3] * T(ref.y()) - (T(ref.z()) * q[0] - T(ref.x()) * q[2]);
    const T vz = T(ref.w()) * q[2] - q[3] * T(ref.z()) - (T(ref.x()) * q[1] - T(ref.y()) * q[0]);
    r[0] = T(s * wr) * vx;
    r[1] = T(s * wr) * vy;
    r[2] = T(s * wr) * vz;
    for (int i = 0; i < 3; ++i) r[3 + i] = T(1000 * wt) * (t[i] - T(refT[i]));
    return true;
  }
  static ceres::CostFunction* create(const Eigen::Isometry3d& pose, double rotationWeight, double translationWeight) {
    return new ceres::AutoDiffCostFunction<ObjectTie, 6, 4, 3>(
        new ObjectTie{Eigen::Quaterniond(pose.rotation()), pose.translation(), std::sqrt(rotationWeight), std::sqrt(translationWeight)});
  }
};

// An object's own depth points as the curvature of their SDF cost at object-track's pose:
// 0.5 e^T H e in ObjectTie's coordinates e (rotation 2 vec(q_ref^-1 q), translation in m), H the
// Gauss-Newton Hessian of the SDF term there. Object-track's pose is that data's minimum
// already; solving the points again here moved every object to this stage's own robust
// estimator's minimum (0.005 to 0.009 deg more median error on the synthetic world). With this
// term an object stays where it was unless a hand pushes it, and then gives way as stiffly as
// its points would; and it is smooth in the input, unlike a rule on which objects a hand
// touches (a chunked run's object-track, 2 um off, flipped such a rule: 1.2 mm on a joint).
struct DataStiffness {
  Eigen::Quaterniond ref;
  Eigen::Vector3d refT;
  Eigen::Matrix<double, 6, 6> Lt;  // H = Lt^T Lt
  template <typename T>
  bool operator()(const T* q, const T* t, T* r) const {
    const T w = T(ref.w()) * q[3] + T(ref.x()) * q[0] + T(ref.y()) * q[1] + T(ref.z()) * q[2];
    const double s = (w < T(0)) ? -2.0 : 2.0;
    T e[6];
    e[0] = T(s) * (T(ref.w()) * q[0] - q[3] * T(ref.x()) - (T(ref.y()) * q[2] - T(ref.z()) * q[1]));
    e[1] = T(s) * (T(ref.w()) * q[1] - q[3] * T(ref.y()) - (T(ref.z()) * q[0] - T(ref.x()) * q[2]));
    e[2] = T(s) * (T(ref.w()) * q[2] - q[3] * T(ref.z()) - (T(ref.x()) * q[1] - T(ref.y()) * q[0]));
    for (int i = 0; i < 3; ++i) e[3 + i] = t[i] - T(refT[i]);
    for (int i = 0; i < 6; ++i) {
      r[i] = T(0);
      for (int j = 0; j < 6; ++j) r[i] += T(Lt(i, j)) * e[j];
    }
    return true;
  }
};

// The Hessian above, from the SDF points cost's Jacobian at `pose` (ambient q, t) through
// dq/de = 0.5 [w_ref I + [v_ref]x ; -v_ref^T] (q = q_ref (e/2, 1) to first order).
ceres::CostFunction* makeDataStiffness(const Eigen::Isometry3d& pose, const std::vector<Eigen::Vector3d>& points,
                                       const std::vector<double>& weights, const sdf::SdfGrid* grid) {
  const Eigen::Quaterniond q0(pose.rotation());
  const Eigen::Vector3d t0 = pose.translation();
  std::unique_ptr<ceres::CostFunction> sdfCost(objects::makeSdfPointsCost(points, weights, grid));
  const std::size_t n = points.size();
  std::vector<double> residuals(n), jq(4 * n), jt(3 * n);
  const double* params[2] = {q0.coeffs().data(), t0.data()};
  double* jacobians[2] = {jq.data(), jt.data()};
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  if (n > 0 && sdfCost->Evaluate(params, residuals.data(), jacobians)) {
    const Eigen::Vector3d v = q0.vec();
    Eigen::Matrix3d vx;
    vx << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    Eigen::Matrix<double, 4, 3> dq;
    dq.topRows<3>() = 0.5 * (q0.w() * Eigen::Matrix3d::Identity() + vx);
    dq.row(3) = -0.5 * v.transpose();
    for (std::size_t i = 0; i < n; ++i) {
      Eigen::Matrix<double, 1, 6> row;
      row.head<3>() = Eigen::Map<const Eigen::Matrix<double, 1, 4>>(jq.data() + 4 * i) * dq;
      row.tail<3>() = Eigen::Map<const Eigen::Matrix<double, 1, 3>>(jt.data() + 3 * i);
      H += row.transpose() * row;
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(H);
  const Eigen::Matrix<double, 6, 1> root = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return new ceres::AutoDiffCostFunction<DataStiffness, 6, 4, 3>(new DataStiffness{q0, t0, root.asDiagonal() * eig.eigenvectors().transpose()});
}

// A hand's pose against a reference, per part: global rotation (rad), PCA values, translation
// (mm); a weight of 0 leaves that part free. The tie, the smoothness and (with a zero
// reference) the PCA prior of eq. 4.
struct HandTie {
  Pose51 ref;
  double wr, wpca, wt;
  template <typename T>
  bool operator()(const T* p, T* r) const {
    for (int i = 0; i < 51; ++i) r[i] = T(i < 3 ? wr : i < 48 ? wpca : 1000 * wt) * (p[i] - T(ref[i]));
    return true;
  }
  static ceres::CostFunction* create(const Pose51& ref, double rotation, double pca, double translation) {
    return new ceres::AutoDiffCostFunction<HandTie, 51, 51>(new HandTie{ref, std::sqrt(rotation), std::sqrt(pca), std::sqrt(translation)});
  }
};

// A joint an annotator held: the distance (mm) of MANO's joint to where it was put, weighted.
struct HeldJointCost {
  const hands::ManoJointsModel* model;
  int joint;
  Eigen::Vector3d target;
  double w;
  template <typename T>
  bool operator()(const T* p, T* r) const {
    T joints[63];
    hands::manoJoints(*model, p, joints);
    for (int i = 0; i < 3; ++i) r[i] = T(1000 * w) * (joints[3 * joint + i] - T(target[i]));
    return true;
  }
  static ceres::CostFunction* create(const hands::ManoJointsModel& model, int joint, const Eigen::Vector3d& target, double weight) {
    return new ceres::AutoDiffCostFunction<HeldJointCost, 3, 51>(new HeldJointCost{&model, joint, target, std::sqrt(weight)});
  }
};

// The interpenetration term: r_i = sqrt(w) * 1000 * min(0, SDF_o(R^T (v_i(theta) - t))) for
// candidate hand vertices i, over the hand's pose and the object's (q, t). Derivatives: the
// grid's analytic gradient g, the skinning's vertex Jacobian, and R's derivatives in q.
class PenetrationCost : public ceres::CostFunction {
 public:
  PenetrationCost(const hands::ManoSurfaceModel& surface, const hands::ShapedMano& shaped, std::vector<int> ids, const sdf::SdfGrid* grid,
                  double weight)
      : surface_(surface), shaped_(shaped), ids_(std::move(ids)), grid_(grid), scale_(1000 * std::sqrt(weight)) {
    set_num_residuals(static_cast<int>(ids_.size()));
    *mutable_parameter_block_sizes() = {hands::kManoPoseSize, 4, 3};
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* q = parameters[1];
    const double* t = parameters[2];
    const bool wantPose = jacobians && jacobians[0];
    hands::RowMatrixX3<double> values;
    hands::PoseJacobian jv;
    hands::posedVertices(surface_, shaped_, parameters[0], ids_, values, wantPose ? &jv : nullptr);
    const Eigen::Matrix3d R = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).toRotationMatrix();
    Eigen::Matrix3d dR[4];
    if (jacobians && jacobians[1]) objects::rotationDerivatives(q, dR);
    const Eigen::Vector3d tt(t[0], t[1], t[2]);
    for (std::size_t i = 0; i < ids_.size(); ++i) {
      const Eigen::Vector3d v = values.row(static_cast<Eigen::Index>(i)).transpose() - tt;
      Eigen::Vector3d g;
      const double d = grid_->sampleWithGradient(R.transpose() * v, g);
      const bool inside = d < 0;
      residuals[i] = inside ? scale_ * d : 0.0;
      if (!jacobians) continue;
      const Eigen::Vector3d worldGradient = inside ? Eigen::Vector3d(scale_ * (R * g)) : Eigen::Vector3d::Zero();
      if (wantPose)
        for (int k = 0; k < hands::kManoPoseSize; ++k)
          jacobians[0][i * hands::kManoPoseSize + k] = worldGradient.dot(jv.block<3, 1>(3 * static_cast<Eigen::Index>(i), k));
      if (jacobians[1])
        for (int k = 0; k < 4; ++k) jacobians[1][i * 4 + k] = inside ? scale_ * v.dot(dR[k] * g) : 0.0;
      if (jacobians[2])
        for (int k = 0; k < 3; ++k) jacobians[2][i * 3 + k] = -worldGradient[k];
    }
    return true;
  }

 private:
  const hands::ManoSurfaceModel& surface_;
  const hands::ShapedMano& shaped_;
  std::vector<int> ids_;
  const sdf::SdfGrid* grid_;
  double scale_;
};

std::vector<Eigen::Vector3d> thinned(const std::vector<Eigen::Vector3f>& points, int maxPoints) {
  std::vector<Eigen::Vector3d> out;
  const std::size_t stride = maxPoints > 0 ? points.size() / static_cast<std::size_t>(maxPoints) + 1 : 1;
  for (std::size_t i = 0; i < points.size(); i += stride)
    if (points[i].allFinite()) out.push_back(points[i].cast<double>());
  return out;
}

Eigen::Isometry3d poseOf(const Eigen::Quaterniond& q, const Eigen::Vector3d& t) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = q.normalized().toRotationMatrix();
  pose.translation() = t;
  return pose;
}

struct HandState {
  const HandInput* in;
  hands::ManoSurfaceModel surface;
  hands::ShapedMano shaped;
  Pose51 pose;
  std::vector<Eigen::Vector3d> points;
  hands::RowMatrixX3<double> posed;  // all vertices at `pose`
  std::shared_ptr<const hands::ManoJointsModel> joints;  // only for a hand with held joints
  std::vector<Eigen::Vector3d> vertices() const {
    std::vector<Eigen::Vector3d> v(static_cast<std::size_t>(posed.rows()));
    for (Eigen::Index i = 0; i < posed.rows(); ++i) v[static_cast<std::size_t>(i)] = posed.row(i).transpose();
    return v;
  }
};

std::string inputProblem(const std::vector<ObjectInput>& objects, const std::vector<HandInput>& handsIn) {
  for (const auto& o : objects)
    if (!o.grid || o.grid->empty()) return "object " + o.id + " has no SDF grid";
  for (const auto& h : handsIn)
    if (!h.model || !h.pose.allFinite()) return std::string(h.side == 0 ? "right" : "left") + " hand: no model or a non-finite input pose";
  return {};
}

// A frame's parameter blocks (the objects' (q, t) and the hands' 51 values, all starting at
// the inputs) and its points; the round's band points and IRLS weights live here because the
// ceres::Problem of the round reads them.
struct FrameState {
  const JointParams& params;
  const std::vector<ObjectInput>& objects;
  std::vector<Eigen::Quaterniond> q;
  std::vector<Eigen::Vector3d> t;
  std::vector<std::vector<Eigen::Vector3d>> objectPoints;
  std::vector<const sdf::SdfGrid*> grids;
  std::vector<HandState> handStates;
  std::vector<std::vector<Eigen::Vector3d>> band;  // at the input pose: what DataStiffness is made of
  std::vector<std::vector<double>> weights;

  FrameState(const JointParams& p, const std::vector<ObjectInput>& objectsIn, const std::vector<HandInput>& handsIn)
      : params(p), objects(objectsIn) {
    const std::size_t K = objects.size();
    q.resize(K), t.resize(K), objectPoints.resize(K), grids.resize(K);
    for (std::size_t k = 0; k < K; ++k) {
      q[k] = Eigen::Quaterniond(objects[k].world_from_object.rotation());
      t[k] = objects[k].world_from_object.translation();
      objectPoints[k] = thinned(objects[k].points, params.max_object_points);
      grids[k] = objects[k].grid;
    }
    // The object points near the input's surface and their robust weights there, as a mean
    // (m^2 -> mm^2): the SDF term whose curvature DataStiffness keeps.
    band.assign(K, {});
    weights.assign(K, {});
    for (std::size_t k = 0; k < K; ++k) {
      const Eigen::Isometry3d objectFromWorld = objects[k].world_from_object.inverse();
      for (const auto& point : objectPoints[k]) {
        const double d = std::abs(grids[k]->sample(objectFromWorld * point));
        if (d > params.object_band_m) continue;
        band[k].push_back(point);
        weights[k].push_back(d > params.huber_m ? params.huber_m / d : 1.0);
      }
      for (auto& w : weights[k]) w *= params.object_sdf * 1e6 / static_cast<double>(band[k].size());
    }
    handStates.reserve(handsIn.size());
    for (const auto& h : handsIn) {
      handStates.push_back({&h, hands::ManoSurfaceModel(*h.model), hands::shapeMano(*h.model, h.betas), h.pose, thinned(h.points, params.max_points), {}, {}});
      if (!h.held_joints.empty()) handStates.back().joints = std::make_shared<const hands::ManoJointsModel>(hands::makeManoJointsModel(*h.model, h.betas));
    }
    poseHands();
  }

  void poseHands() {
    std::vector<int> allVertices(hands::kManoVertices);
    std::iota(allVertices.begin(), allVertices.end(), 0);
    for (auto& h : handStates) hands::posedVertices(h.surface, h.shaped, h.pose.data(), allVertices, h.posed, nullptr);
  }

  std::vector<Eigen::Isometry3d> currentObjects() const {
    std::vector<Eigen::Isometry3d> out(q.size());
    for (std::size_t k = 0; k < q.size(); ++k) out[k] = poseOf(q[k], t[k]);
    return out;
  }

  // One round's terms at the current poses (hands posed): surface matches and interpenetration
  // candidates are chosen here and stay fixed within the round.
  void addRoundTerms(ceres::Problem& problem) {
    const std::size_t K = objects.size();
    for (std::size_t k = 0; k < K; ++k) {
      problem.AddParameterBlock(q[k].coeffs().data(), 4, new ceres::EigenQuaternionManifold);
      problem.AddParameterBlock(t[k].data(), 3);
      if (!band[k].empty())
        problem.AddResidualBlock(makeDataStiffness(objects[k].world_from_object, band[k], weights[k], grids[k]), nullptr, q[k].coeffs().data(),
                                 t[k].data());
      problem.AddResidualBlock(ObjectTie::create(objects[k].world_from_object, params.tie_rotation, params.tie_translation), nullptr,
                               q[k].coeffs().data(), t[k].data());
      if (objects[k].previous)
        problem.AddResidualBlock(ObjectTie::create(*objects[k].previous, params.smooth_rotation, params.smooth_translation), nullptr,
                                 q[k].coeffs().data(), t[k].data());
      if (objects[k].held) {
        problem.SetParameterBlockConstant(q[k].coeffs().data());
        problem.SetParameterBlockConstant(t[k].data());
      }
    }
    for (auto& h : handStates) {
      double* pose = h.pose.data();
      const auto matches = hands::matchSurfacePoints(h.surface, h.posed, h.points, params.surface_max_distance_m, params.huber_m, params.hand_surface);
      if (!matches.empty()) problem.AddResidualBlock(hands::makeSurfacePointsCost(h.surface, h.shaped, matches), nullptr, pose);
      problem.AddResidualBlock(HandTie::create(h.in->pose, params.tie_rotation, params.tie_pca, params.tie_translation), nullptr, pose);
      problem.AddResidualBlock(HandTie::create(Pose51::Zero(), 0, params.pose_prior, 0), nullptr, pose);
      if (h.in->previous) problem.AddResidualBlock(HandTie::create(*h.in->previous, params.smooth_rotation, 0, params.smooth_translation), nullptr, pose);
      for (const auto& [joint, target] : h.in->held_joints)
        problem.AddResidualBlock(HeldJointCost::create(*h.joints, joint, target, params.held_joint), nullptr, pose);
      // Candidates of the interpenetration term: the vertices near or inside each object now.
      for (std::size_t k = 0; k < K; ++k) {
        if (!grids[k]->is_signed) continue;
        const Eigen::Isometry3d objectFromWorld = poseOf(q[k], t[k]).inverse();
        std::vector<int> ids;
        for (Eigen::Index v = 0; v < h.posed.rows(); ++v)
          if (grids[k]->sample(objectFromWorld * Eigen::Vector3d(h.posed.row(v).transpose())) < params.penetration_band_m) ids.push_back(static_cast<int>(v));
        if (!ids.empty())
          problem.AddResidualBlock(new PenetrationCost(h.surface, h.shaped, std::move(ids), grids[k], params.penetration), nullptr, pose,
                                   q[k].coeffs().data(), t[k].data());
      }
    }
  }
};

}  // namespace

double penetrationDepth(const std::vector<Eigen::Vector3d>& vertices, const std::vector<const sdf::SdfGrid*>& grids,
                        const std::vector<Eigen::Isometry3d>& worldFromObject) {
  double deepest = 0;
  for (std::size_t k = 0; k < grids.size(); ++k) {
    if (!grids[k] || !grids[k]->is_signed) continue;
    const Eigen::Isometry3d objectFromWorld = worldFromObject[k].inverse();
    for (const auto& v : vertices) deepest = std::max(deepest, -grids[k]->sample(objectFromWorld * v));
  }
  return deepest;
}

JointResult JointRefiner::refine(const std::vector<ObjectInput>& objects, const std::vector<HandInput>& handsIn) const {
  JointResult result;
  result.reason = inputProblem(objects, handsIn);
  if (!result.reason.empty()) return result;

  FrameState s(params_, objects, handsIn);
  const std::size_t K = objects.size();
  std::vector<hands::RowMatrixX3<double>> inputVertices;
  for (const auto& h : s.handStates) {
    result.penetration_before_m.push_back(penetrationDepth(h.vertices(), s.grids, s.currentObjects()));
    inputVertices.push_back(h.posed);
  }

  for (int round = 0; round < params_.rounds; ++round) {
    ceres::Problem problem;
    s.addRoundTerms(problem);
    ceres::Solver::Options options;
    // Block sparse: each object block meets only its points, each hand only its own; the dense
    // normal equations spent most of the time multiplying zeros.
    options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    options.max_num_iterations = params_.iterations;
    options.function_tolerance = 1e-6;
    options.num_threads = 1;
    options.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    result.iterations += static_cast<int>(summary.iterations.size());
    if (summary.termination_type == ceres::FAILURE) {
      result.reason = "the joint solve failed: " + summary.message;
      return result;
    }
    for (auto& qk : s.q) qk.normalize();
    s.poseHands();
  }

  // A hand given deep inside an object can be pushed out the wrong side: a hand that moved
  // farther than any correction of a few mm goes back to its input, and the frame says so.
  bool reverted = false;
  for (std::size_t i = 0; i < s.handStates.size(); ++i) {
    const double moved = (s.handStates[i].posed - inputVertices[i]).rowwise().norm().maxCoeff();
    result.hand_kept_input.push_back(moved > params_.max_hand_shift_m);
    if (moved > params_.max_hand_shift_m) s.handStates[i].pose = s.handStates[i].in->pose, reverted = true;
  }
  if (reverted) s.poseHands();

  // An object that fits its own depth points worse than it came in, by more than the noise,
  // was pushed by a hand term (a hand given inside it) rather than pulled by its points: it
  // keeps its input, as a hand does.
  const auto rmsSdf = [&](std::size_t k, const Eigen::Isometry3d& worldFromObject) {
    const Eigen::Isometry3d objectFromWorld = worldFromObject.inverse();
    double sum = 0;
    int n = 0;
    for (const auto& p : s.objectPoints[k]) {
      const double d = s.grids[k]->sample(objectFromWorld * p);
      if (std::abs(d) > params_.object_band_m) continue;
      sum += d * d, ++n;
    }
    return n ? std::sqrt(sum / n) : 0.0;
  };
  result.objects = s.currentObjects();
  for (std::size_t k = 0; k < K; ++k) {
    const double before = rmsSdf(k, objects[k].world_from_object), after = rmsSdf(k, result.objects[k]);
    const bool keep = after > before + params_.max_object_sdf_increase_m;
    result.object_kept_input.push_back(keep);
    if (keep) result.objects[k] = objects[k].world_from_object;
    result.object_rms_sdf_m.push_back(keep ? before : after);
  }
  for (const auto& h : s.handStates) {
    double sum = 0;
    const auto matches = hands::matchSurfacePoints(h.surface, h.posed, h.points, params_.surface_max_distance_m, params_.huber_m, 1.0, &sum);
    result.hand_rms_surface_m.push_back(matches.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(matches.size())));
    result.hands.push_back(h.pose);
    result.penetration_after_m.push_back(penetrationDepth(h.vertices(), s.grids, result.objects));
  }
  result.ok = true;
  return result;
}

struct JointLoss::Impl {
  FrameState state;
  std::unique_ptr<ceres::Problem> problem;
  std::vector<double*> blocks;  // objects' q, t, then hands' poses: the gradient's order
  Impl(const JointParams& p, const std::vector<ObjectInput>& o, const std::vector<HandInput>& h) : state(p, o, h) {}
};

JointLoss::JointLoss(const JointParams& params, const std::vector<ObjectInput>& objects, const std::vector<HandInput>& handsIn) {
  if (const auto reason = inputProblem(objects, handsIn); !reason.empty()) throw std::invalid_argument(reason);
  impl_ = std::make_unique<Impl>(params, objects, handsIn);
  for (std::size_t k = 0; k < objects.size(); ++k) {
    impl_->blocks.push_back(impl_->state.q[k].coeffs().data());
    impl_->blocks.push_back(impl_->state.t[k].data());
  }
  for (auto& h : impl_->state.handStates) impl_->blocks.push_back(h.pose.data());
  rematch();
}

JointLoss::~JointLoss() = default;

void JointLoss::rematch() {
  impl_->state.poseHands();
  impl_->problem = std::make_unique<ceres::Problem>();
  impl_->state.addRoundTerms(*impl_->problem);
}

int JointLoss::tangentSize() const {
  return static_cast<int>(6 * impl_->state.q.size() + hands::kManoPoseSize * impl_->state.handStates.size());
}

double JointLoss::evaluate(std::vector<double>* gradient) {
  ceres::Problem::EvaluateOptions options;
  options.parameter_blocks = impl_->blocks;
  options.num_threads = 1;
  double cost = 0;
  impl_->problem->Evaluate(options, &cost, nullptr, gradient, nullptr);
  return cost;
}

void JointLoss::step(const std::vector<double>& delta) {
  auto& s = impl_->state;
  std::size_t i = 0;
  const ceres::EigenQuaternionManifold rotation;
  for (std::size_t k = 0; k < s.q.size(); ++k, i += 6) {
    Eigen::Quaterniond moved;
    rotation.Plus(s.q[k].coeffs().data(), delta.data() + i, moved.coeffs().data());
    s.q[k] = moved;
    for (int a = 0; a < 3; ++a) s.t[k][a] += delta[i + 3 + static_cast<std::size_t>(a)];
  }
  for (auto& h : s.handStates)
    for (int a = 0; a < hands::kManoPoseSize; ++a, ++i) h.pose[a] += delta[i];
}

std::vector<Eigen::Isometry3d> JointLoss::objects() const { return impl_->state.currentObjects(); }

std::vector<hands::Pose51> JointLoss::hands() const {
  std::vector<hands::Pose51> out;
  for (const auto& h : impl_->state.handStates) out.push_back(h.pose);
  return out;
}

}  // namespace hocap::joint
