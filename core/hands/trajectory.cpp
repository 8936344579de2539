#include "hands/trajectory.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>

namespace hocap::hands {

const std::array<int, 21>& mediaPipeParents() {
  static const std::array<int, 21> parents = [] {
    std::array<int, 21> p{};
    p[0] = -1;
    for (int finger = 0; finger < 5; ++finger)
      for (int k = 0; k < 4; ++k) p[static_cast<std::size_t>(1 + 4 * finger + k)] = k == 0 ? 0 : 4 * finger + k;
    return p;
  }();
  return parents;
}

std::vector<double> smoothingSpline(const std::vector<double>& y, const std::vector<double>& w, double lambda) {
  const int n = static_cast<int>(y.size());
  if (n < 3 || lambda <= 0) return y;
  // Unit knot spacing: Q is n x (n-2) with columns (1, -2, 1), R is (n-2) x (n-2) tridiagonal
  // (2/3 on the diagonal, 1/6 beside it). Solve (R + lambda Q^T W^-1 Q) gamma = Q^T y, then
  // f = y - lambda W^-1 Q gamma; gamma are the spline's second derivatives at the knots.
  const int m = n - 2;
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(static_cast<std::size_t>(9 * m));
  auto invW = [&](int i) { return 1.0 / std::max(1e-9, w[static_cast<std::size_t>(i)]); };
  const double q[3] = {1, -2, 1};
  for (int a = 0; a < m; ++a) {
    for (int b = std::max(0, a - 2); b <= std::min(m - 1, a + 2); ++b) {
      double v = 0;
      if (a == b) v += 2.0 / 3;
      if (std::abs(a - b) == 1) v += 1.0 / 6;
      // (Q^T W^-1 Q)_ab = sum_i Q_ia Q_ib / w_i, Q_ia nonzero for i in a..a+2.
      double s = 0;
      for (int i = std::max(a, b); i <= std::min(a, b) + 2; ++i) s += q[i - a] * q[i - b] * invW(i);
      v += lambda * s;
      t.emplace_back(a, b, v);
    }
  }
  Eigen::SparseMatrix<double> A(m, m);
  A.setFromTriplets(t.begin(), t.end());
  Eigen::VectorXd rhs(m);
  for (int a = 0; a < m; ++a) rhs[a] = y[static_cast<std::size_t>(a)] - 2 * y[static_cast<std::size_t>(a + 1)] + y[static_cast<std::size_t>(a + 2)];
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(A);
  const Eigen::VectorXd gamma = solver.solve(rhs);
  std::vector<double> f = y;
  for (int i = 0; i < n; ++i) {
    double qg = 0;
    for (int a = std::max(0, i - 2); a <= std::min(m - 1, i); ++a) qg += q[i - a] * gamma[a];
    f[static_cast<std::size_t>(i)] -= lambda * invW(i) * qg;
  }
  return f;
}

std::vector<double> smoothingSplineWithin(const std::vector<double>& y, const std::vector<double>& w, double lambda, double rmsLimit) {
  if (lambda <= 0 || y.size() < 3) return y;
  auto departure = [&](const std::vector<double>& f) {
    double s = 0, ws = 0;
    for (std::size_t i = 0; i < y.size(); ++i) s += w[i] * (f[i] - y[i]) * (f[i] - y[i]), ws += w[i];
    return std::sqrt(s / std::max(1e-12, ws));
  };
  auto f = smoothingSpline(y, w, lambda);
  if (departure(f) <= rmsLimit) return f;
  // The departure grows with lambda: bisect between a lambda that keeps within and lambda.
  double lo = std::log(lambda * 1e-4), hi = std::log(lambda);
  std::vector<double> best = smoothingSpline(y, w, std::exp(lo));
  if (departure(best) > rmsLimit) return best;
  for (int it = 0; it < 12; ++it) {
    const double mid = 0.5 * (lo + hi);
    auto g = smoothingSpline(y, w, std::exp(mid));
    if (departure(g) <= rmsLimit) lo = mid, best = std::move(g);
    else hi = mid;
  }
  return best;
}

namespace {

// Linear interpolation over gaps of at most maxGap frames between two measured frames.
// Returns which frames were filled.
std::vector<bool> fillGaps(std::vector<std::optional<Eigen::Vector3d>>& track, int maxGap) {
  std::vector<bool> filled(track.size(), false);
  int last = -1;
  for (int i = 0; i < static_cast<int>(track.size()); ++i) {
    if (!track[static_cast<std::size_t>(i)]) continue;
    if (last >= 0 && i - last > 1 && i - last - 1 <= maxGap) {
      const Eigen::Vector3d a = *track[static_cast<std::size_t>(last)], b = *track[static_cast<std::size_t>(i)];
      for (int k = last + 1; k < i; ++k) {
        track[static_cast<std::size_t>(k)] = a + (b - a) * (double(k - last) / double(i - last));
        filled[static_cast<std::size_t>(k)] = true;
      }
    }
    last = i;
  }
  return filled;
}

}  // namespace

std::vector<JointFrame> fillAndSmooth(const std::vector<JointFrame>& raw, const TrajectoryParams& params,
                                      const std::vector<std::array<double, 21>>* weights) {
  const int n = static_cast<int>(raw.size());
  std::vector<JointFrame> out(raw.size());
  for (int j = 0; j < 21; ++j) {
    std::vector<std::optional<Eigen::Vector3d>> track(raw.size());
    for (int f = 0; f < n; ++f) {
      const auto& p = raw[static_cast<std::size_t>(f)][static_cast<std::size_t>(j)];
      if (p && p->allFinite()) track[static_cast<std::size_t>(f)] = p;
    }
    const auto filled = fillGaps(track, params.max_gap);
    // Smooth each run of consecutive frames on its own: across a long gap nothing is known.
    for (int begin = 0; begin < n;) {
      if (!track[static_cast<std::size_t>(begin)]) {
        ++begin;
        continue;
      }
      int end = begin;
      while (end < n && track[static_cast<std::size_t>(end)]) ++end;
      std::vector<double> w;
      for (int f = begin; f < end; ++f) {
        double wf = filled[static_cast<std::size_t>(f)] ? params.filled_weight : 1.0;
        if (weights && !filled[static_cast<std::size_t>(f)]) wf *= std::max(0.05, (*weights)[static_cast<std::size_t>(f)][static_cast<std::size_t>(j)]);
        w.push_back(wf);
      }
      for (int axis = 0; axis < 3; ++axis) {
        std::vector<double> y;
        for (int f = begin; f < end; ++f) y.push_back((*track[static_cast<std::size_t>(f)])[axis]);
        const auto s = smoothingSplineWithin(y, w, params.smoothing, params.noise_m);
        for (int f = begin; f < end; ++f) {
          auto& o = out[static_cast<std::size_t>(f)][static_cast<std::size_t>(j)];
          if (!o) o = Eigen::Vector3d::Zero();
          (*o)[axis] = s[static_cast<std::size_t>(f - begin)];
        }
      }
      begin = end;
    }
  }
  if (!params.bone_lengths) return out;
  // Median length of every bone over the frames that have both ends, then each frame's bones
  // set to it from the wrist outwards, moving the joints below with the corrected one.
  const auto& parents = mediaPipeParents();
  std::array<double, 21> median{};
  for (int j = 1; j < 21; ++j) {
    std::vector<double> lengths;
    for (const auto& frame : out) {
      const auto& c = frame[static_cast<std::size_t>(j)];
      const auto& p = frame[static_cast<std::size_t>(parents[static_cast<std::size_t>(j)])];
      if (c && p) lengths.push_back((*c - *p).norm());
    }
    if (lengths.empty()) continue;
    std::nth_element(lengths.begin(), lengths.begin() + static_cast<std::ptrdiff_t>(lengths.size() / 2), lengths.end());
    median[static_cast<std::size_t>(j)] = lengths[lengths.size() / 2];
  }
  for (auto& frame : out)
    for (int j = 1; j < 21; ++j) {  // parents precede children in MediaPipe order
      auto& c = frame[static_cast<std::size_t>(j)];
      const auto& p = frame[static_cast<std::size_t>(parents[static_cast<std::size_t>(j)])];
      const double L = median[static_cast<std::size_t>(j)];
      if (!c || !p || L <= 0) continue;
      const Eigen::Vector3d bone = *c - *p;
      if (bone.norm() < 1e-9) continue;
      const Eigen::Vector3d delta = *p + bone.normalized() * L - *c;
      // The rest of the finger moves with this joint (they follow it in the order).
      const int fingerEnd = 1 + 4 * ((j - 1) / 4) + 4;
      for (int k = j; k < fingerEnd; ++k)
        if (auto& d = frame[static_cast<std::size_t>(k)]) *d += delta;
    }
  return out;
}

}  // namespace hocap::hands
