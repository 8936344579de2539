#include "objects/sdf_tracker.h"
#include "geometry/se3.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace hocap::objects {
namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

// The unknown is object_from_world M = (R, t), so that a point's object-frame position is
// l = R p + t. A step d = (w, v) moves it to Exp(w) l + v: the Jacobian of SDF(l) is then
// (l x g, g) with g the grid's gradient, no chain rule through a parameterisation.
struct ObjectFromWorld {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

ObjectFromWorld fromWorldFromObject(const Eigen::Isometry3d& T) {
  ObjectFromWorld m;
  m.R = T.linear().transpose();
  m.t = -m.R * T.translation();
  return m;
}

Eigen::Isometry3d worldFromObject(const ObjectFromWorld& m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = m.R.transpose();
  T.translation() = -m.R.transpose() * m.t;
  return T;
}

ObjectFromWorld retract(const ObjectFromWorld& m, const Vec6& d) {
  const Eigen::Matrix3d E = geometry::rotationFromAxisAngle(d.head<3>());
  ObjectFromWorld out;
  out.R = E * m.R;
  // Orthonormal again: thousands of small steps over a recording must not drift off SO(3).
  const Eigen::Quaterniond q(out.R);
  out.R = q.normalized().toRotationMatrix();
  out.t = E * m.t + d.tail<3>();
  return out;
}

// Cost (sum of squares) and Gauss-Newton normal equations H d = -b at one pose.
struct Normal {
  Mat6 H = Mat6::Zero();
  Vec6 b = Vec6::Zero();
  double cost = 0;
};

// The data term's sums, point by point: Huber cost with the reweighted least-squares weights
// of this pose. The upper triangle of H and b in plain arrays: Eigen's 6x6 outer product would
// touch all 36 entries per point.
struct DataSums {
  double h[21] = {}, b[6] = {}, cost = 0;
  void add(const Eigen::Vector3d& l, double s, const Eigen::Vector3d& g, double huber) {
    const double a = std::abs(s);
    double w = 1;
    if (huber > 0 && a > huber) {
      w = huber / a;
      cost += 2 * huber * a - huber * huber;
    } else {
      cost += s * s;
    }
    const Eigen::Vector3d c = l.cross(g);
    const double J[6] = {c.x(), c.y(), c.z(), g.x(), g.y(), g.z()};
    int k = 0;
    for (int i = 0; i < 6; ++i) {
      const double wi = w * J[i];
      b[i] += wi * s;
      for (int j = i; j < 6; ++j) h[k++] += wi * J[j];
    }
  }
  void into(Normal& n) const {
    int k = 0;
    for (int i = 0; i < 6; ++i) {
      n.b[i] += b[i];
      for (int j = i; j < 6; ++j, ++k) {
        n.H(i, j) += h[k];
        if (i != j) n.H(j, i) += h[k];
      }
    }
    n.cost += cost;
  }
};

// The data term on `points` (object-frame positions come from m).
void addData(const std::vector<Eigen::Vector3d>& points, const sdf::SdfGrid& grid, const ObjectFromWorld& m, double huber, Normal& n) {
  DataSums sums;
  for (const auto& p : points) {
    const Eigen::Vector3d l = m.R * p + m.t;
    Eigen::Vector3d g;
    const double s = grid.sampleWithGradient(l, g);
    sums.add(l, s, g, huber);
  }
  sums.into(n);
}

// weight * (|log(R_ref^T R_T) / 2|^2 + |t_T - t_ref|^2) of world_from_object T = M^-1: the
// quaternion-difference tie of the paper's smoothness term, to first order. Under a step,
// R_T becomes R_T Exp(-w) and t_T becomes t_T - R_T v.
void addTie(const ObjectFromWorld& m, const Eigen::Isometry3d& ref, double weight, Normal& n) {
  const Eigen::Matrix3d RT = m.R.transpose();
  const Eigen::Vector3d tT = -RT * m.t;
  const Eigen::Vector3d rr = 0.5 * geometry::axisAngleFromRotation(ref.linear().transpose() * RT);
  const Eigen::Vector3d rt = tT - ref.translation();
  n.cost += weight * (rr.squaredNorm() + rt.squaredNorm());
  n.H.topLeftCorner<3, 3>() += weight * 0.25 * Eigen::Matrix3d::Identity();
  n.b.head<3>() += weight * -0.5 * rr;
  n.H.bottomRightCorner<3, 3>() += weight * Eigen::Matrix3d::Identity();
  n.b.tail<3>() += weight * -(RT.transpose() * rt);
}

// The gate: weight * (excess beyond the gate)^2, for rotation (half-angle, as addTie) and
// translation separately; zero within it.
void addGate(const ObjectFromWorld& m, const Eigen::Isometry3d& prior, double weight, double gateRad, double gateM, Normal& n) {
  const Eigen::Matrix3d RT = m.R.transpose();
  const Eigen::Vector3d e = geometry::axisAngleFromRotation(prior.linear().transpose() * RT);
  const double angle = e.norm();
  if (angle > gateRad) {
    const Eigen::Vector3d u = e / angle;
    const double excess = angle - gateRad;
    const Eigen::Vector3d r = 0.5 * excess * u;
    // d excess/dw = -u; the direction u turns with w at rate 1/angle.
    const Eigen::Matrix3d J = -0.5 * (u * u.transpose() + excess / angle * (Eigen::Matrix3d::Identity() - u * u.transpose()));
    n.cost += weight * r.squaredNorm();
    n.H.topLeftCorner<3, 3>() += weight * J.transpose() * J;
    n.b.head<3>() += weight * J.transpose() * r;
  }
  const Eigen::Vector3d d = -RT * m.t - prior.translation();
  const double dist = d.norm();
  if (dist > gateM) {
    const Eigen::Vector3d u = d / dist;
    const double excess = dist - gateM;
    const Eigen::Vector3d r = excess * u;
    const Eigen::Matrix3d J = -(u * u.transpose() + excess / dist * (Eigen::Matrix3d::Identity() - u * u.transpose())) * RT;
    n.cost += weight * r.squaredNorm();
    n.H.bottomRightCorner<3, 3>() += weight * J.transpose() * J;
    n.b.tail<3>() += weight * J.transpose() * r;
  }
}

// The hold of undetermined directions: a quadratic pull toward the prior along the directions
// `basis` (6 x k, in steps d scaled to metres by `scale`), each with its share in `shares`.
struct Undetermined {
  Eigen::Matrix<double, 6, Eigen::Dynamic> basis;  // columns: unit directions in scaled steps
  std::vector<double> shares;
  Vec6 scale = Vec6::Ones();
};

void addHold(const ObjectFromWorld& m, const Eigen::Isometry3d& prior, double weight, const Undetermined& u, Normal& n) {
  if (u.basis.cols() == 0) return;
  const Eigen::Matrix3d RT = m.R.transpose();
  // The step that reaches the prior, to first order: R_T Exp(-w) = R_prior, t_T - R_T v = t_prior.
  Vec6 toPrior;
  toPrior.head<3>() = geometry::axisAngleFromRotation(prior.linear().transpose() * RT);
  toPrior.tail<3>() = RT.transpose() * (-RT * m.t - prior.translation());
  const Vec6 scaled = u.scale.cwiseProduct(toPrior);
  for (Eigen::Index j = 0; j < u.basis.cols(); ++j) {
    const Vec6 dir = u.scale.cwiseProduct(u.basis.col(j));  // J of r = dir . (d - toPrior)
    const double w = weight * u.shares[static_cast<std::size_t>(j)];
    const double r = -u.basis.col(j).dot(scaled);
    n.cost += w * r * r;
    n.H += w * dir * dir.transpose();
    n.b += w * dir * r;
  }
}

// The directions of the data term's curvature `H` that are below `ambiguity` of the strongest,
// rotations scaled by the points' spread `radius` so that both kinds are metres of motion.
Undetermined undeterminedDirections(const Mat6& H, double radius, double ambiguity) {
  Undetermined u;
  u.scale << radius, radius, radius, 1, 1, 1;
  const Vec6 inv = u.scale.cwiseInverse();
  const Mat6 scaled = inv.asDiagonal() * H * inv.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Mat6> eig(scaled);
  const double top = eig.eigenvalues().maxCoeff();
  if (!(top > 0) || ambiguity <= 0) return u;
  std::vector<int> weak;
  for (int j = 0; j < 6; ++j)
    if (eig.eigenvalues()[j] < ambiguity * top) weak.push_back(j);
  u.basis.resize(6, static_cast<Eigen::Index>(weak.size()));
  for (std::size_t j = 0; j < weak.size(); ++j) {
    u.basis.col(static_cast<Eigen::Index>(j)) = eig.eigenvectors().col(weak[j]);
    // Fully held when the points say nothing, less as they start to: no step at the threshold.
    u.shares.push_back(1.0 - std::max(0.0, eig.eigenvalues()[weak[j]]) / (ambiguity * top));
  }
  return u;
}

// The points sorted by the block of grid cells (4^3) they fall in at `m`: the grid of a
// hand-held object is megabytes, and points in capture order jump across it, each sample a
// cache miss. In block order neighbours share cache lines through every pass of the solve
// (the pose moves by millimetres, the order stays good).
std::vector<Eigen::Vector3d> inGridOrder(const std::vector<Eigen::Vector3f>& points, const sdf::SdfGrid& grid, const ObjectFromWorld& m) {
  const Eigen::Vector3i blocks = (grid.dims.array() + 3) / 4;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> keys(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d g = (m.R * points[i].cast<double>() + m.t - grid.origin) / (4 * grid.voxel);
    std::uint32_t key = 0;
    for (int a = 2; a >= 0; --a) {
      const int c = std::clamp(static_cast<int>(std::floor(g[a])), 0, blocks[a] - 1);
      key = key * static_cast<std::uint32_t>(blocks[a]) + static_cast<std::uint32_t>(c);
    }
    keys[i] = {key, static_cast<std::uint32_t>(i)};
  }
  std::sort(keys.begin(), keys.end());
  std::vector<Eigen::Vector3d> out(points.size());
  for (std::size_t i = 0; i < keys.size(); ++i) out[i] = points[keys[i].second].cast<double>();
  return out;
}

}  // namespace

SdfTracker::SdfTracker(const sdf::SdfGrid& grid, TrackerParams params) : grid_(grid), params_(std::move(params)) {}

TrackResult SdfTracker::track(const std::vector<Eigen::Vector3f>& points, const Eigen::Isometry3d& start,
                              const std::optional<Eigen::Isometry3d>& reference, const std::optional<Eigen::Isometry3d>& prior) const {
  TrackResult result;
  result.world_from_object = start;
  if (points.empty()) {
    result.reason = "no points of the object in any view";
    return result;
  }
  ObjectFromWorld m = fromWorldFromObject(start);
  const std::vector<Eigen::Vector3d> ordered = inGridOrder(points, grid_, m);
  std::vector<Eigen::Vector3d> band;
  const double gateRad = params_.prior_gate_deg * M_PI / 180;
  for (std::size_t b = 0; b < params_.bands_m.size(); ++b) {
    const double width = params_.bands_m[b];
    const bool last = b + 1 == params_.bands_m.size();
    // Coarse to fine in points as well: every earlier band only has to bring the pose into the
    // last band's reach, and a quarter of the points does that as well as all of them.
    const std::size_t stride = !last && ordered.size() > 4000 ? 4 : 1;
    // The band's points and the data term at the band's start in one pass.
    band.clear();
    DataSums startSums;
    for (std::size_t i = 0; i < ordered.size(); i += stride) {
      const Eigen::Vector3d& p = ordered[i];
      const Eigen::Vector3d l = m.R * p + m.t;
      Eigen::Vector3d g;
      const double sdf = grid_.sampleWithGradient(l, g);
      if (std::abs(sdf) >= width) continue;
      band.push_back(p);
      startSums.add(l, sdf, g, params_.huber_m);
    }
    Normal data;
    startSums.into(data);
    if (static_cast<int>(band.size()) < params_.min_points) {
      result.reason = "only " + std::to_string(band.size()) + " points within " + std::to_string(width) + " m of the surface";
      return result;
    }
    const double count = static_cast<double>(band.size());
    const double smooth = reference && params_.smoothness > 0 ? params_.smoothness * count : 0;
    const double tie = prior && params_.prior_weight > 0 ? params_.prior_weight * count : 0;
    // Which directions the points leave open is a property of the shape seen from here: found
    // once per band, at its start, so that every step of the band minimises the same cost.
    Undetermined open;
    double holdWeight = 0;
    if (tie > 0) {
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      for (const auto& p : band) centre += m.R * p + m.t;
      centre /= count;
      double spread = 0;
      for (const auto& p : band) spread += (m.R * p + m.t - centre).squaredNorm();
      const double radius = std::max(1e-3, std::sqrt(spread / count));
      open = undeterminedDirections(data.H, radius, params_.ambiguity);
      // As strong on a rotation as the quadratic tie was (per half-angle^2): scaled steps are
      // metres, a rotation's are radius times its angle.
      holdWeight = tie / (4 * radius * radius);
    }
    auto addTerms = [&](const ObjectFromWorld& at, Normal& n) {
      if (smooth > 0) addTie(at, *reference, smooth, n);
      if (tie > 0) {
        addGate(at, *prior, tie, gateRad, params_.prior_gate_m, n);
        addHold(at, *prior, holdWeight, open, n);
      }
    };
    auto evaluate = [&](const ObjectFromWorld& at) {
      Normal n;
      addData(band, grid_, at, params_.huber_m, n);
      addTerms(at, n);
      return n;
    };
    Normal current = data;
    addTerms(m, current);
    // Earlier bands stop when a step improves the cost by under 0.1% (they only bring the pose
    // into reach); the last band converges fully.
    const double tolerance = last ? 1e-7 : 1e-3;
    double lambda = 1e-4;
    for (int it = 0; it < params_.iterations_per_band; ++it) {
      Mat6 A = current.H;
      for (int k = 0; k < 6; ++k) A(k, k) += lambda * std::max(current.H(k, k), 1e-12 * count);
      const Vec6 step = A.ldlt().solve(-current.b);
      if (!step.allFinite()) break;
      const ObjectFromWorld next = retract(m, step);
      // A step under a thousandth of a degree and a micrometre changes nothing anyone can
      // measure: taken without another pass over the points.
      if (step.head<3>().norm() < 4e-6 && step.tail<3>().norm() < 2e-7) {
        m = next;
        break;
      }
      Normal trial = evaluate(next);
      ++result.iterations;
      if (trial.cost < current.cost) {
        const double gain = (current.cost - trial.cost) / std::max(current.cost, 1e-300);
        m = next;
        current = trial;
        lambda = std::max(lambda / 3, 1e-9);
        if (gain < tolerance) break;
      } else {
        lambda *= 8;
        if (lambda > 1e6) break;
      }
    }
  }
  result.world_from_object = worldFromObject(m);
  const double cap = params_.bands_m.back();
  double sum = 0, capped = 0;
  int kept = 0;
  for (const auto& p : ordered) {
    const double s = grid_.sample(Eigen::Vector3d(m.R * p + m.t));
    capped += std::min(cap * cap, s * s);
    if (std::abs(s) < cap) sum += s * s, ++kept;
  }
  result.points = kept;
  result.rms_sdf_m = std::sqrt(sum / std::max(1, kept));
  result.inlier_fraction = static_cast<double>(kept) / static_cast<double>(points.size());
  result.score = capped / static_cast<double>(points.size());
  result.ok = true;
  return result;
}

}  // namespace hocap::objects
