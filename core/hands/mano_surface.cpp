// Ceres lives here and in few other files: its templates are heavy on a 2-core build machine.
#include "hands/mano_surface.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "hands/mano_forward.h"

namespace hocap::hands {
namespace {

constexpr int J = kManoJoints;
constexpr int kFull = 3 * J;  // axis-angles of the 16 joints, the chain's own unknowns
using Jet48 = ceres::Jet<double, kFull>;

// World rotation Rg_j and the skinning offset a_j = t_j - Rg_j J_j of every joint, in T = double
// or in Jets over the 48 axis-angles (the chain rule along the kinematic tree, done by Ceres).
template <typename T>
struct Chain {
  Eigen::Matrix<T, 3, 3> Rg[J];
  Eigen::Matrix<T, 3, 1> tg[J];  // joint positions before the translation
  Eigen::Matrix<T, 3, 1> a[J];
};

template <typename T>
void buildChain(const ManoModel& m, const ShapedMano& shaped, const Eigen::Matrix3d* R, const Eigen::Matrix3d (*dR)[3], Chain<T>& c) {
  auto& tg = c.tg;
  for (int j = 0; j < J; ++j) {
    Eigen::Matrix<T, 3, 3> Rj;
    for (int r = 0; r < 3; ++r)
      for (int s = 0; s < 3; ++s) {
        Rj(r, s) = T(R[j](r, s));
        if constexpr (!std::is_same_v<T, double>)
          for (int k = 0; k < 3; ++k) Rj(r, s).v[3 * j + k] = dR[j][k](r, s);
      }
    const int p = m.parents[static_cast<std::size_t>(j)];
    const Eigen::Vector3d& rest = shaped.restJoints[static_cast<std::size_t>(j)];
    if (p < 0) {
      c.Rg[j] = Rj;
      tg[j] = rest.cast<T>();
    } else {
      c.Rg[j] = c.Rg[p] * Rj;
      tg[j] = c.Rg[p] * (rest - shaped.restJoints[static_cast<std::size_t>(p)]).cast<T>() + tg[p];
    }
    c.a[j] = tg[j] - c.Rg[j] * rest.cast<T>();
  }
}

// Ericson's closest point on triangle abc (Real-Time Collision Detection, 5.1.5), by regions.
Eigen::Vector3d closestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                  const Eigen::Vector3d& c, Eigen::Vector3d& bary) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return bary = {1, 0, 0}, a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bary = {0, 1, 0}, b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return bary = {1 - v, v, 0}, a + v * ab;
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return bary = {0, 0, 1}, c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return bary = {1 - w, 0, w}, a + w * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return bary = {0, 1 - w, w}, b + w * (c - b);
  }
  const double denom = 1 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  bary = {1 - v - w, v, w};
  return a + v * ab + w * ac;
}

// r_i = s_i n_i . (p_i - sum_k b_ik v_k(pose51)), one block for all points (Ceres' per-block
// bookkeeping would cost more than the residuals); the vertices' Jacobians are computed once
// per evaluation for the distinct vertices the matches touch.
class SurfacePointsCost : public ceres::CostFunction {
 public:
  SurfacePointsCost(const ManoSurfaceModel& surface, const ShapedMano& shaped, std::vector<SurfaceMatch> matches)
      : surface_(surface), shaped_(shaped), matches_(std::move(matches)), slots_(matches_.size()) {
    std::vector<int> slotOf(kManoVertices, -1);
    for (std::size_t i = 0; i < matches_.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        int& s = slotOf[static_cast<std::size_t>(matches_[i].vertex[static_cast<std::size_t>(k)])];
        if (s < 0) {
          s = static_cast<int>(ids_.size());
          ids_.push_back(matches_[i].vertex[static_cast<std::size_t>(k)]);
        }
        slots_[i][static_cast<std::size_t>(k)] = s;
      }
    set_num_residuals(static_cast<int>(matches_.size()));
    mutable_parameter_block_sizes()->push_back(kManoPoseSize);
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const bool wantJacobian = jacobians && jacobians[0];
    RowMatrixX3<double>& v = values_;
    PoseJacobian& dv = jacobian_;
    posedVertices(surface_, shaped_, parameters[0], ids_, v, wantJacobian ? &dv : nullptr);
    for (std::size_t i = 0; i < matches_.size(); ++i) {
      const SurfaceMatch& m = matches_[i];
      const double s = 1000 * std::sqrt(m.weight);
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (int k = 0; k < 3; ++k) c += m.barycentric[k] * v.row(slots_[i][static_cast<std::size_t>(k)]).transpose();
      residuals[i] = s * m.normal.dot(m.point - c);
      if (!wantJacobian) continue;
      // dr/dpose = -s sum_k b_k n^T dv_k/dpose, as plain loops over the rows (small Eigen
      // products on dynamic blocks cost more than their arithmetic here).
      double* row = jacobians[0] + i * kManoPoseSize;
      std::fill(row, row + kManoPoseSize, 0.0);
      for (int k = 0; k < 3; ++k)
        for (int a = 0; a < 3; ++a) {
          const double f = -s * m.barycentric[k] * m.normal[a];
          const double* d = dv.data() + (3 * slots_[i][static_cast<std::size_t>(k)] + a) * kManoPoseSize;
          for (int p = 0; p < kManoPoseSize; ++p) row[p] += f * d[p];
        }
    }
    return true;
  }

 private:
  const ManoSurfaceModel& surface_;
  const ShapedMano& shaped_;
  std::vector<SurfaceMatch> matches_;
  std::vector<std::array<int, 3>> slots_;  // rows of the distinct vertices
  std::vector<int> ids_;
  // Kept between evaluations (the fit's problem is solved on one thread): no megabyte per call.
  mutable RowMatrixX3<double> values_;
  mutable PoseJacobian jacobian_;
};

}  // namespace

ManoSurfaceModel::ManoSurfaceModel(const ManoModel& m) : model(&m), poseDirs(m.poseDirs), weights(kManoVertices), vertexFaces(kManoVertices) {
  for (int v = 0; v < kManoVertices; ++v)
    for (int j = 0; j < J; ++j)
      if (m.weights(v, j) != 0.0) weights[static_cast<std::size_t>(v)].emplace_back(j, m.weights(v, j));
  for (int f = 0; f < m.faces.rows(); ++f)
    for (int k = 0; k < 3; ++k) vertexFaces[static_cast<std::size_t>(m.faces(f, k))].push_back(f);
}

ShapedMano shapeMano(const ManoModel& m, const std::array<double, 10>& betas) {
  ShapedMano s;
  const Eigen::Map<const Eigen::Matrix<double, kManoShapes, 1>> b(betas.data());
  const Eigen::VectorXd offsets = m.shapeDirs * b;  // S beta, row 3v + axis
  s.vertices = m.vTemplate + Eigen::Map<const RowMatrixX3<double>>(offsets.data(), kManoVertices, 3);
  for (int j = 0; j < J; ++j) s.restJoints[static_cast<std::size_t>(j)] = (m.jRegressor.row(j) * s.vertices).transpose();
  return s;
}

namespace {

// The pose's local rotations with their derivatives by their own axis-angle (3 Jet lanes
// each), and the pose blend shapes' input (R_j - I), joints 1..15 (MANO eq. 3).
struct Kinematics {
  Eigen::Matrix3d R[J], dR[J][3];
  Eigen::Matrix<double, kManoPoseBlends, 1> poseMap;
  Eigen::Vector3d trans;
};

void kinematics(const ManoModel& m, const double* pose51, Kinematics& k) {
  double full[kFull];
  fullAxisAngles(m.handsComponents, m.handsMean, pose51, full);
  for (int j = 0; j < J; ++j) {
    ceres::Jet<double, 3> w[3];
    for (int i = 0; i < 3; ++i) w[i] = ceres::Jet<double, 3>(full[3 * j + i], i);
    const auto Rj = axisAngleToRotation(w);
    for (int r = 0; r < 3; ++r)
      for (int s = 0; s < 3; ++s) {
        k.R[j](r, s) = Rj(r, s).a;
        for (int i = 0; i < 3; ++i) k.dR[j][i](r, s) = Rj(r, s).v[i];
      }
  }
  for (int j = 1; j < J; ++j)
    for (int r = 0; r < 3; ++r)
      for (int s = 0; s < 3; ++s) k.poseMap[(j - 1) * 9 + r * 3 + s] = k.R[j](r, s) - (r == s ? 1.0 : 0.0);
  k.trans = Eigen::Vector3d(pose51[48], pose51[49], pose51[50]);
}

using FullJacobian = Eigen::Matrix<double, Eigen::Dynamic, kFull, Eigen::RowMajor>;
using FullJacobianMap = Eigen::Map<FullJacobian>;

// A per-thread scratch for the derivatives by the 48 axis-angles: a fit evaluates its cost
// hundreds of times, and a fresh megabyte each time costs more in page faults than the maths.
FullJacobianMap fullScratch(Eigen::Index rows) {
  thread_local std::vector<double> buffer;
  if (buffer.size() < static_cast<std::size_t>(rows * kFull)) buffer.resize(static_cast<std::size_t>(rows * kFull));
  return FullJacobianMap(buffer.data(), rows, kFull);
}

// Skinned vertices `ids` into rows of `values` (from row `at`); with `dq`, their derivatives by
// the 48 axis-angles into rows 3 (at + i) + axis.
template <typename T>
void skin(const ManoSurfaceModel& surface, const ShapedMano& shaped, const Kinematics& k, const Chain<T>& c, const std::vector<int>& ids,
          Eigen::Index at, RowMatrixX3<double>& values, FullJacobianMap* dq) {
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const int v = ids[i];
    // T_P(beta, theta) of the vertex: shape, then pose blend shapes.
    Eigen::Vector3d x = shaped.vertices.row(v).transpose();
    for (int axis = 0; axis < 3; ++axis) x[axis] += surface.poseDirs.row(3 * v + axis).dot(k.poseMap);
    const Eigen::Index row = at + static_cast<Eigen::Index>(i);
    if constexpr (std::is_same_v<T, double>) {
      Eigen::Vector3d p = k.trans;
      for (const auto& [j, w] : surface.weights[static_cast<std::size_t>(v)]) p += w * (c.Rg[j] * x + c.a[j]);
      values.row(row) = p.transpose();
    } else {
      // Skinning (MANO eq. 2): v = sum_j w_j (Rg_j x + a_j) + t, through the chain's Jets.
      Eigen::Matrix3d Rb = Eigen::Matrix3d::Zero();
      Eigen::Vector3d p = k.trans;
      auto d = dq->middleRows<3>(3 * row);
      d.setZero();
      for (const auto& [j, w] : surface.weights[static_cast<std::size_t>(v)])
        for (int r = 0; r < 3; ++r) {
          Jet48 e = c.a[j](r);
          for (int s = 0; s < 3; ++s) {
            e += c.Rg[j](r, s) * x[s];
            Rb(r, s) += w * c.Rg[j](r, s).a;
          }
          p[r] += w * e.a;
          d.row(r) += w * e.v.transpose();
        }
      // Pose blend shapes: dx / dw_ji = P_v[:, 9(j-1) .. 9j] vec(dR_j / dw_ji), then skinned.
      for (int j = 1; j < J; ++j)
        for (int n = 0; n < 3; ++n) {
          Eigen::Vector3d dx;
          for (int axis = 0; axis < 3; ++axis) {
            const double* P = surface.poseDirs.row(3 * v + axis).data() + 9 * (j - 1);
            double sum = 0;
            for (int r = 0; r < 3; ++r)
              for (int s = 0; s < 3; ++s) sum += P[3 * r + s] * k.dR[j][n](r, s);
            dx[axis] = sum;
          }
          d.col(3 * j + n) += Rb * dx;
        }
      values.row(row) = p.transpose();
    }
  }
}

// Back to pose51: the finger axis-angles are the PCA coefficients times hands_components (one
// product for all rows); the translation adds one to one.
void toPose(const ManoModel& m, const FullJacobianMap& dq, PoseJacobian& out) {
  if (out.rows() != dq.rows()) out.resize(dq.rows(), kManoPoseSize);
  out.leftCols<3>() = dq.leftCols<3>();
  out.middleCols<kManoPcaComponents>(3).noalias() = dq.middleCols<kManoPcaComponents>(3) * m.handsComponents.transpose();
  out.rightCols<3>().setZero();
  for (Eigen::Index r = 0; r < dq.rows(); ++r) out(r, 48 + r % 3) = 1;
}

}  // namespace

void posedVertices(const ManoSurfaceModel& surface, const ShapedMano& shaped, const double* pose51, const std::vector<int>& ids,
                   RowMatrixX3<double>& values, PoseJacobian* jacobian) {
  const ManoModel& m = *surface.model;
  Kinematics k;
  kinematics(m, pose51, k);
  if (values.rows() != static_cast<Eigen::Index>(ids.size())) values.resize(static_cast<Eigen::Index>(ids.size()), 3);
  if (!jacobian) {
    Chain<double> c;
    buildChain(m, shaped, k.R, k.dR, c);
    skin(surface, shaped, k, c, ids, 0, values, nullptr);
    return;
  }
  Chain<Jet48> c;
  buildChain(m, shaped, k.R, k.dR, c);
  FullJacobianMap dq = fullScratch(3 * static_cast<Eigen::Index>(ids.size()));
  skin(surface, shaped, k, c, ids, 0, values, &dq);
  toPose(m, dq, *jacobian);
}

void posedJoints(const ManoSurfaceModel& surface, const ShapedMano& shaped, const double* pose51, RowMatrixX3<double>& joints21,
                 PoseJacobian* jacobian) {
  const ManoModel& m = *surface.model;
  Kinematics k;
  kinematics(m, pose51, k);
  const auto tipIds = manoFingertipVertices(m.side);
  const std::vector<int> tips(tipIds.begin(), tipIds.end());
  RowMatrixX3<double> tipValues(5, 3);
  joints21.resize(kManoOutputJoints, 3);
  auto assemble = [&](auto& c, FullJacobianMap* dqTips, FullJacobianMap* dq) {
    for (int i = 0; i < kManoOutputJoints; ++i) {
      const int n = kManoToMediaPipe[static_cast<std::size_t>(i)];
      if (n >= J) {
        joints21.row(i) = tipValues.row(n - J);
        if (dq) dq->middleRows<3>(3 * i) = dqTips->middleRows<3>(3 * (n - J));
        continue;
      }
      for (int a = 0; a < 3; ++a) {
        if constexpr (std::is_same_v<std::decay_t<decltype(c.tg[0](0))>, double>) {
          joints21(i, a) = c.tg[n](a) + k.trans[a];
        } else {
          joints21(i, a) = c.tg[n](a).a + k.trans[a];
          dq->row(3 * i + a) = c.tg[n](a).v.transpose();
        }
      }
    }
  };
  if (!jacobian) {
    Chain<double> c;
    buildChain(m, shaped, k.R, k.dR, c);
    skin(surface, shaped, k, c, tips, 0, tipValues, nullptr);
    assemble(c, nullptr, nullptr);
    return;
  }
  Chain<Jet48> c;
  buildChain(m, shaped, k.R, k.dR, c);
  FullJacobian tipsStore(15, kFull), jointsStore(3 * kManoOutputJoints, kFull);  // small: on the heap once
  FullJacobianMap dqTips(tipsStore.data(), 15, kFull), dq(jointsStore.data(), 3 * kManoOutputJoints, kFull);
  skin(surface, shaped, k, c, tips, 0, tipValues, &dqTips);
  assemble(c, &dqTips, &dq);
  toPose(m, dq, *jacobian);
}

VertexGrid::VertexGrid(const RowMatrixX3<double>& vertices, double cell) : vertices_(vertices), cell_(cell) {
  const Eigen::Vector3d lo = vertices.colwise().minCoeff().transpose(), hi = vertices.colwise().maxCoeff().transpose();
  origin_ = lo.array() - cell;
  dims_ = (((hi - lo) / cell).array().floor() + 3).cast<int>();
  const auto cells = static_cast<std::size_t>(dims_.prod());
  cellStart_.assign(cells + 1, 0);
  std::vector<int> cellOf(static_cast<std::size_t>(vertices.rows()));
  for (Eigen::Index v = 0; v < vertices.rows(); ++v) {
    const Eigen::Vector3i c = ((vertices.row(v).transpose() - origin_) / cell).array().floor().cast<int>();
    cellOf[static_cast<std::size_t>(v)] = (c.z() * dims_.y() + c.y()) * dims_.x() + c.x();
    ++cellStart_[static_cast<std::size_t>(cellOf[static_cast<std::size_t>(v)]) + 1];
  }
  for (std::size_t i = 1; i <= cells; ++i) cellStart_[i] += cellStart_[i - 1];
  cellVertices_.resize(static_cast<std::size_t>(vertices.rows()));
  std::vector<int> fill(cellStart_.begin(), cellStart_.end() - 1);
  for (std::size_t v = 0; v < cellOf.size(); ++v)
    cellVertices_[static_cast<std::size_t>(fill[static_cast<std::size_t>(cellOf[v])]++)] = static_cast<int>(v);
}

template <typename F>
void VertexGrid::forNeighbours(const Eigen::Vector3d& p, F&& f) const {
  const Eigen::Vector3d g = (p - origin_) / cell_;
  if (!g.allFinite() || g.cwiseAbs().maxCoeff() > 1e6) return;  // far away: no neighbours, no overflow
  const Eigen::Vector3i c = g.array().floor().cast<int>();
  for (int z = std::max(c.z() - 1, 0); z <= std::min(c.z() + 1, dims_.z() - 1); ++z)
    for (int y = std::max(c.y() - 1, 0); y <= std::min(c.y() + 1, dims_.y() - 1); ++y)
      for (int x = std::max(c.x() - 1, 0); x <= std::min(c.x() + 1, dims_.x() - 1); ++x) {
        const auto cell = static_cast<std::size_t>((z * dims_.y() + y) * dims_.x() + x);
        for (int i = cellStart_[cell]; i < cellStart_[cell + 1]; ++i) f(cellVertices_[static_cast<std::size_t>(i)]);
      }
}

std::array<int, VertexGrid::kNearest> VertexGrid::nearest(const Eigen::Vector3d& p) const {
  std::array<int, kNearest> ids;
  ids.fill(-1);
  std::array<double, kNearest> d2{};
  d2.fill(std::numeric_limits<double>::infinity());
  forNeighbours(p, [&](int v) {
    double d = (vertices_.row(v).transpose() - p).squaredNorm();
    int id = v;
    for (std::size_t k = 0; k < kNearest; ++k)
      if (d < d2[k]) {
        std::swap(d, d2[k]);
        std::swap(id, ids[k]);
      }
  });
  return ids;
}

bool VertexGrid::anyWithin(const Eigen::Vector3d& p, double radius) const {
  bool found = false;
  forNeighbours(p, [&](int v) { found = found || (vertices_.row(v).transpose() - p).squaredNorm() <= radius * radius; });
  return found;
}

PosedSurface::PosedSurface(const ManoSurfaceModel& surface, const RowMatrixX3<double>& vertices, double cell)
    : surface_(surface), vertices_(vertices), grid_(vertices, cell) {}

PosedSurface::Hit PosedSurface::closest(const Eigen::Vector3d& p) const {
  Hit best;
  best.distance = std::numeric_limits<double>::infinity();
  const auto& faces = surface_.model->faces;
  int tried[128];
  int numTried = 0;
  for (int v : grid_.nearest(p)) {
    if (v < 0) break;
    for (int f : surface_.vertexFaces[static_cast<std::size_t>(v)]) {
      if (std::find(tried, tried + numTried, f) != tried + numTried) continue;
      if (numTried < 128) tried[numTried++] = f;
      const std::array<int, 3> ids{faces(f, 0), faces(f, 1), faces(f, 2)};
      const Eigen::Vector3d a = vertices_.row(ids[0]).transpose(), b = vertices_.row(ids[1]).transpose(),
                            c = vertices_.row(ids[2]).transpose();
      const Eigen::Vector3d n = (b - a).cross(c - a);
      if (n.squaredNorm() < 1e-20) continue;  // degenerate
      Eigen::Vector3d bary;
      const Eigen::Vector3d q = closestOnTriangle(p, a, b, c, bary);
      const double d = (p - q).norm();
      if (d < best.distance) {
        best = {true, f, ids, bary, q, n.normalized(), d};
      }
    }
  }
  return best;
}

std::vector<SurfaceMatch> matchSurfacePoints(const ManoSurfaceModel& surface, const RowMatrixX3<double>& posed,
                                             const std::vector<Eigen::Vector3d>& points, double maxDistance, double huber, double total,
                                             double* sumSquared) {
  const PosedSurface mesh(surface, posed, 0.01);
  std::vector<SurfaceMatch> matches;
  double sum = 0;
  for (const auto& p : points) {
    if (!p.allFinite()) continue;
    const auto hit = mesh.closest(p);
    if (!hit.found || hit.distance > maxDistance) continue;
    const double robust = hit.distance > huber ? huber / hit.distance : 1.0;
    matches.push_back({p, hit.normal, hit.vertex, hit.barycentric, robust});
    sum += hit.distance * hit.distance;
  }
  for (auto& m : matches) m.weight *= total / static_cast<double>(matches.size());
  if (sumSquared) *sumSquared = sum;
  return matches;
}

ceres::CostFunction* makeSurfacePointsCost(const ManoSurfaceModel& surface, const ShapedMano& shaped, std::vector<SurfaceMatch> matches) {
  return new SurfacePointsCost(surface, shaped, std::move(matches));
}

std::vector<Eigen::Vector3f> isolateHandPoints(const std::vector<Eigen::Vector3f>& cloud, const ManoOutput& posed, double radius,
                                               const RowMatrixX3<int>* faces) {
  std::vector<Eigen::Vector3f> out;
  if (posed.vertices.rows() == 0 || !(radius > 0)) return out;
  if (!faces) {
    const VertexGrid grid(posed.vertices, radius);
    for (const auto& p : cloud)
      if (grid.anyWithin(p.cast<double>(), radius)) out.push_back(p);
    return out;
  }
  // A point within radius of a triangle lies within radius + the longest edge of its corners.
  std::vector<std::vector<int>> vertexFaces(static_cast<std::size_t>(posed.vertices.rows()));
  double longest = 0;
  for (Eigen::Index f = 0; f < faces->rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      vertexFaces[static_cast<std::size_t>((*faces)(f, k))].push_back(static_cast<int>(f));
      longest = std::max(longest, (posed.vertices.row((*faces)(f, k)) - posed.vertices.row((*faces)(f, (k + 1) % 3))).norm());
    }
  const VertexGrid grid(posed.vertices, radius + longest);
  // The cloud is everything no object claims (the table, arms): most of it is far from the
  // hand's box, and a box test is far cheaper than the grid's neighbour search.
  const Eigen::Vector3d lo = posed.vertices.colwise().minCoeff().transpose().array() - radius,
                        hi = posed.vertices.colwise().maxCoeff().transpose().array() + radius;
  for (const auto& q : cloud) {
    const Eigen::Vector3d p = q.cast<double>();
    if ((p.array() < lo.array()).any() || (p.array() > hi.array()).any()) continue;
    bool near = false;
    for (int v : grid.nearest(p)) {
      if (v < 0 || near) break;
      for (int f : vertexFaces[static_cast<std::size_t>(v)]) {
        Eigen::Vector3d bary;
        const Eigen::Vector3d c = closestOnTriangle(p, posed.vertices.row((*faces)(f, 0)).transpose(), posed.vertices.row((*faces)(f, 1)).transpose(),
                                                    posed.vertices.row((*faces)(f, 2)).transpose(), bary);
        if ((c - p).squaredNorm() <= radius * radius) {
          near = true;
          break;
        }
      }
    }
    if (near) out.push_back(q);
  }
  return out;
}

}  // namespace hocap::hands
