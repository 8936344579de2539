#include "concurrency/parallel_for.h"
#include "hololens/pv_pose_refiner.h"
#include "geometry/se3.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <thread>
#include <tuple>

namespace hocap::hololens {
namespace {

using Iso = Eigen::Isometry3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
constexpr int kObjectLabels = 4;  // label values 1..4 are objects, 5 and 6 hands

// A distance map sampled between pixels, with its gradient: the chamfer residual and its
// derivative in the image.
struct DistanceMap {
  cv::Mat d;  // CV_32F, working px; empty = no evidence

  bool sample(double u, double v, double& value, Eigen::Vector2d& grad) const {
    if (u < 1 || v < 1 || u > d.cols - 2 || v > d.rows - 2) return false;
    const auto at = [&](double x, double y) {
      const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
      const double fx = x - x0, fy = y - y0;
      const float* r0 = d.ptr<float>(y0);
      const float* r1 = d.ptr<float>(std::min(y0 + 1, d.rows - 1));
      const int x1 = std::min(x0 + 1, d.cols - 1);
      return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x1]);
    };
    value = at(u, v);
    grad = {0.5 * (at(u + 1, v) - at(u - 1, v)), 0.5 * (at(u, v + 1) - at(u, v - 1))};
    return true;
  }
};

cv::Mat distanceTo(const cv::Mat& features) {
  cv::Mat inverted = features == 0, d;
  cv::distanceTransform(inverted, d, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  return d;
}

// The PV evidence at matching resolution: distance to the image edges, and to the boundary of
// each object's mask.
struct Prepared {
  DistanceMap edges;
  std::array<DistanceMap, kObjectLabels + 1> maskBoundary;  // [label]
  std::array<cv::Mat, kObjectLabels + 1> mask;               // CV_8U 0/255 per label
};

Prepared prepare(const PvEvidence& ev, const cv::Size& work, const PvRefineParams& p) {
  Prepared out;
  if (!ev.color.empty() && ev.color.type() == CV_8UC3) {
    cv::Mat small, grey, edges;
    cv::resize(ev.color, small, work, 0, 0, cv::INTER_AREA);
    cv::cvtColor(small, grey, cv::COLOR_BGR2GRAY);
    cv::GaussianBlur(grey, grey, {3, 3}, 0);
    cv::Canny(grey, edges, p.canny_low, p.canny_high, 3, true);
    out.edges.d = distanceTo(edges);
  }
  if (!ev.mask.empty() && ev.mask.type() == CV_8UC1) {
    for (int k = 1; k <= kObjectLabels; ++k) {
      const cv::Mat full = ev.mask == k;
      if (cv::countNonZero(full) == 0) continue;
      // Area-resampled and thresholded: the same pixel centres as the scaled K.
      cv::Mat area, m;
      cv::resize(full, area, work, 0, 0, cv::INTER_AREA);
      m = area >= 128;
      if (cv::countNonZero(m) == 0) continue;
      cv::Mat eroded;
      cv::erode(m, eroded, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}), {-1, -1}, 1, cv::BORDER_CONSTANT, 0);
      out.maskBoundary[static_cast<std::size_t>(k)].d = distanceTo(m - eroded);
      out.mask[static_cast<std::size_t>(k)] = m;
    }
  }
  return out;
}

struct ContourPoint {
  Eigen::Vector3d world;
  int label;
};

struct Render {
  cv::Mat labels;
  std::vector<ContourPoint> contour;
};

// The occluding contour of every label: pixels whose neighbour is background or farther away
// (where something nearer covers a label, the contour belongs to the nearer one).
Render render(const geometry::PinholeCamera& cam, const SceneDrawFn& draw, int frame, int maxPerLabel) {
  geometry::Rasterizer r(cam);
  r.clear();
  draw(r, frame);
  Render out;
  out.labels = r.labels().clone();
  const cv::Mat& L = r.labels();
  const cv::Mat& D = r.depth();
  std::array<std::vector<std::pair<int, int>>, 7> pixels;
  for (int v = 1; v + 1 < L.rows; ++v) {
    const auto* l = L.ptr<std::uint8_t>(v);
    const auto* d = D.ptr<float>(v);
    for (int u = 1; u + 1 < L.cols; ++u) {
      const int label = l[u];
      if (label == 0 || label > 6) continue;
      const std::array<std::pair<int, int>, 4> nb{{{u - 1, v}, {u + 1, v}, {u, v - 1}, {u, v + 1}}};
      for (const auto& [x, y] : nb) {
        const float dq = D.at<float>(y, x);
        if (L.at<std::uint8_t>(y, x) != label && (dq == 0.f || dq > d[u] + 0.01f)) {
          pixels[static_cast<std::size_t>(label)].push_back({u, v});
          break;
        }
      }
    }
  }
  for (int label = 1; label <= 6; ++label) {
    const auto& px = pixels[static_cast<std::size_t>(label)];
    const std::size_t stride = std::max<std::size_t>(1, (px.size() + static_cast<std::size_t>(maxPerLabel) - 1) / static_cast<std::size_t>(maxPerLabel));
    for (std::size_t i = 0; i < px.size(); i += stride) {
      const auto [u, v] = px[i];
      out.contour.push_back({cam.unprojectWorld(u, v, D.at<float>(v, u)), label});
    }
  }
  return out;
}

// IoU over the object labels of the rendered scene against the mask, as the reference scores
// a PV pose; nothing without a mask or without objects in either.
double maskIou(const cv::Mat& rendered, const Prepared& ev) {
  long inter = 0, uni = 0;
  bool any = false;
  for (int k = 1; k <= kObjectLabels; ++k) {
    const cv::Mat& m = ev.mask[static_cast<std::size_t>(k)];
    const cv::Mat r = rendered == k;
    if (m.empty()) continue;
    any = true;
    inter += cv::countNonZero(r & m);
    uni += cv::countNonZero(r | m);
  }
  // Objects rendered where the mask has none count against the overlap too, once a mask exists.
  if (!any) return PvFrameResult::kNone;
  for (int k = 1; k <= kObjectLabels; ++k)
    if (ev.mask[static_cast<std::size_t>(k)].empty()) uni += cv::countNonZero(rendered == k);
  return uni > 0 ? static_cast<double>(inter) / static_cast<double>(uni) : PvFrameResult::kNone;
}

double meanEdgeDistance(const std::vector<ContourPoint>& contour, const geometry::PinholeCamera& cam, const Prepared& ev) {
  if (ev.edges.d.empty()) return PvFrameResult::kNone;
  double sum = 0;
  int n = 0;
  for (const auto& c : contour) {
    const auto p = cam.projectWorld(c.world);
    double value;
    Eigen::Vector2d g;
    if (p && ev.edges.sample(p->x(), p->y(), value, g)) {
      sum += value;
      ++n;
    }
  }
  return n > 0 ? sum / n : PvFrameResult::kNone;
}

// Mask IoU and edge distance (full-resolution px) of the scene rendered at one pose.
std::pair<double, double> measureAt(const geometry::PinholeCamera& cam, const Prepared& ev, const SceneDrawFn& draw, int frame,
                                    const PvRefineParams& p) {
  const auto r = render(cam, draw, frame, p.max_points_per_label);
  return {maskIou(r.labels, ev), meanEdgeDistance(r.contour, cam, ev) / p.scale};
}

}  // namespace

bool validPose(const Iso& pose) {
  if (!pose.matrix().allFinite()) return false;
  const Eigen::Matrix3d r = pose.linear();
  return (r.transpose() * r - Eigen::Matrix3d::Identity()).norm() < 1e-3 && r.determinant() > 0;
}

PvPoseRefiner::PvPoseRefiner(geometry::PinholeCamera pv, PvRefineParams params) : pv_(std::move(pv)), params_(params) {}

PvFrameResult PvPoseRefiner::refineFrame(const Iso& raw, const Iso& prior, const PvEvidence& evidence, const SceneDrawFn& draw,
                                         int frame) const {
  const auto& p = params_;
  PvFrameResult out;
  out.world_from_cam = prior;
  const double s = p.scale;
  const geometry::PinholeCamera cam = geometry::scaledCamera(pv_, s, Iso::Identity());
  const auto at = [&](const Iso& worldFromCam) { return geometry::scaledCamera(pv_, s, worldFromCam); };

  const Prepared ev = prepare(evidence, {cam.width, cam.height}, p);
  bool anyMask = false;
  for (int k = 1; k <= kObjectLabels; ++k) anyMask |= !ev.maskBoundary[static_cast<std::size_t>(k)].d.empty();
  if (validPose(raw)) std::tie(out.iou_before, out.edge_px_before) = measureAt(at(raw), ev, draw, frame, p);
  if (!anyMask && ev.edges.d.empty()) {
    out.reason = "no PV image and no PV mask";
    return out;
  }

  // Everything in working px; sigmas and the gate are given at full resolution.
  const double maskW = 1.0 / std::pow(p.mask_sigma_px * s, 2), edgeW = 1.0 / std::pow(p.edge_sigma_px * s, 2);
  const double huber = p.huber_px * s, gate = p.gate_px * s;
  const Iso priorCamFromWorld = prior.inverse();
  const Eigen::Vector3d priorCentre = prior.translation();
  const double rotW = 1.0 / std::pow(p.prior_rot_deg * M_PI / 180, 2), transW = 1.0 / std::pow(p.prior_trans_m, 2);

  Iso camFromWorld = priorCamFromWorld;
  int used = 0;
  for (int round = 0; round < p.rounds; ++round) {
    const auto rendered = render(at(camFromWorld.inverse()), draw, frame, p.max_points_per_label);
    // Which evidence each contour point is matched to this round: the gate is applied once,
    // at the round's start, so that the residual set stays fixed within the round.
    struct Term {
      const DistanceMap* map;
      Eigen::Vector3d world;
      double weight;
    };
    std::vector<Term> terms;
    for (const auto& c : rendered.contour) {
      const Eigen::Vector3d pc = camFromWorld * c.world;
      if (pc.z() < 0.05) continue;
      const Eigen::Vector3d px = cam.projectCam(pc);
      double value;
      Eigen::Vector2d g;
      if (c.label <= kObjectLabels) {
        const auto& m = ev.maskBoundary[static_cast<std::size_t>(c.label)];
        if (!m.d.empty() && m.sample(px.x(), px.y(), value, g) && value <= gate) terms.push_back({&m, c.world, maskW});
      }
      if (!ev.edges.d.empty() && ev.edges.sample(px.x(), px.y(), value, g) && value <= gate) terms.push_back({&ev.edges, c.world, edgeW});
    }
    used = static_cast<int>(terms.size());
    if (used < p.min_points) {
      out.reason = "too little of the scene matches the PV view (" + std::to_string(used) + " contour points)";
      return out;
    }
    for (int it = 0; it < p.iterations; ++it) {
      Mat6 H = Mat6::Zero();
      Vec6 b = Vec6::Zero();
      const double fx = cam.K(0, 0), fy = cam.K(1, 1);
      for (const auto& t : terms) {
        const Eigen::Vector3d pc = camFromWorld * t.world;
        if (pc.z() < 0.05) continue;
        const Eigen::Vector3d px = cam.projectCam(pc);
        double r;
        Eigen::Vector2d g;
        if (!t.map->sample(px.x(), px.y(), r, g)) continue;
        // d(u,v)/d(pc), and d(pc)/d(omega, v) = [-[pc]x, I] for pc' = exp(omega) pc + v.
        Eigen::Matrix<double, 2, 3> dpi;
        dpi << fx / pc.z(), 0, -fx * pc.x() / (pc.z() * pc.z()), 0, fy / pc.z(), -fy * pc.y() / (pc.z() * pc.z());
        Eigen::Matrix<double, 3, 6> dp;
        dp.leftCols<3>() << 0, pc.z(), -pc.y(), -pc.z(), 0, pc.x(), pc.y(), -pc.x(), 0;
        dp.rightCols<3>().setIdentity();
        const Eigen::Matrix<double, 1, 6> J = g.transpose() * dpi * dp;
        const double w = t.weight * (std::abs(r) <= huber ? 1.0 : huber / std::abs(r));
        H += w * J.transpose() * J;
        b += w * J.transpose() * r;
      }
      // The prior: rotation log(R R_prior^T) + omega, camera centre c - R^T v (first order).
      const Eigen::Matrix3d R = camFromWorld.linear();
      const Eigen::Vector3d eRot = geometry::axisAngleFromRotation(R * priorCamFromWorld.linear().transpose());
      const Eigen::Vector3d centre = -R.transpose() * camFromWorld.translation();
      const Eigen::Vector3d eC = centre - priorCentre;
      H.topLeftCorner<3, 3>() += rotW * Eigen::Matrix3d::Identity();
      b.head<3>() += rotW * eRot;
      const Eigen::Matrix3d Jc = -R.transpose();
      H.bottomRightCorner<3, 3>() += transW * Jc.transpose() * Jc;
      b.tail<3>() += transW * Jc.transpose() * eC;
      const Vec6 delta = H.ldlt().solve(-b);
      if (!delta.allFinite()) {
        out.reason = "the pose update is not finite";
        return out;
      }
      Iso next = Iso::Identity();
      next.linear() = geometry::rotationFromAxisAngle(delta.head<3>());
      next.translation() = delta.tail<3>();
      camFromWorld = next * camFromWorld;
      if (delta.head<3>().norm() < 1e-6 && delta.tail<3>().norm() < 1e-6) break;
    }
  }
  const Iso refined = camFromWorld.inverse();
  if (!validPose(refined)) {
    out.reason = "the refined pose is not a rigid transform";
    return out;
  }
  out.world_from_cam = refined;
  out.refined = true;
  out.contour_points = used;
  return out;
}

std::vector<std::optional<Iso>> PvPoseRefiner::smooth(const std::vector<std::optional<Iso>>& poses, const std::vector<double>& weights,
                                                      int radius, double sigma, double outlierRotRad, double outlierTransM) {
  const int N = static_cast<int>(poses.size());
  std::vector<char> valid(static_cast<std::size_t>(N));
  for (int f = 0; f < N; ++f) {
    const auto& q = poses[static_cast<std::size_t>(f)];
    valid[static_cast<std::size_t>(f)] = q && validPose(*q) && f < static_cast<int>(weights.size()) && weights[static_cast<std::size_t>(f)] > 0;
  }
  std::vector<double> robust(static_cast<std::size_t>(N), 1.0);
  std::vector<std::optional<Iso>> out = poses;
  for (int pass = 0; pass < 3; ++pass) {
    for (int f = 0; f < N; ++f) {
      // The tangent space of the nearest valid pose: rotations are compared as matrices, so
      // the two signs of a quaternion in the file never matter.
      int c = -1;
      for (int d = 0; d <= radius && c < 0; ++d) {
        if (f - d >= 0 && valid[static_cast<std::size_t>(f - d)]) c = f - d;
        else if (f + d < N && valid[static_cast<std::size_t>(f + d)]) c = f + d;
      }
      if (c < 0) continue;
      const Iso& centre = *poses[static_cast<std::size_t>(c)];
      Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
      Eigen::Matrix<double, 3, 6> B = Eigen::Matrix<double, 3, 6>::Zero();
      int n = 0;
      for (int g = std::max(0, f - radius); g <= std::min(N - 1, f + radius); ++g) {
        if (!valid[static_cast<std::size_t>(g)]) continue;
        const double tau = g - f;
        const double w = std::exp(-tau * tau / (2 * sigma * sigma)) * weights[static_cast<std::size_t>(g)] * robust[static_cast<std::size_t>(g)];
        if (w <= 1e-9) continue;
        const Iso& q = *poses[static_cast<std::size_t>(g)];
        Eigen::Matrix<double, 1, 6> y;
        y.head<3>() = geometry::axisAngleFromRotation(q.linear() * centre.linear().transpose()).transpose();
        y.tail<3>() = (q.translation() - centre.translation()).transpose();
        const Eigen::Vector3d phi(1, tau, tau * tau);
        A += w * phi * phi.transpose();
        B += w * phi * y;
        ++n;
      }
      if (n == 0) continue;
      // Quadratic where enough frames support it, else linear, else the weighted mean.
      Eigen::Matrix<double, 1, 6> est;
      const int degree = n >= 5 ? 2 : n >= 2 ? 1 : 0;
      bool solved = false;
      for (int d = degree; d >= 0 && !solved; --d) {
        const int m = d + 1;
        const Eigen::MatrixXd a = A.topLeftCorner(m, m);
        Eigen::LDLT<Eigen::MatrixXd> ldlt(a);
        if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || std::abs(a.determinant()) < 1e-10 * std::pow(a(0, 0), m)) continue;
        const Eigen::MatrixXd x = ldlt.solve(B.topRows(m));
        if (!x.allFinite()) continue;
        est = x.row(0);
        solved = true;
      }
      if (!solved) continue;
      Iso q = Iso::Identity();
      q.linear() = geometry::rotationFromAxisAngle(est.head<3>().transpose()) * centre.linear();
      q.translation() = centre.translation() + est.tail<3>().transpose();
      out[static_cast<std::size_t>(f)] = q;
    }
    // Frames far from their fit (a failed refinement, a glitch of the head tracker) are left
    // out of the next pass (Tukey's biweight on the larger of the two normalised residuals).
    for (int f = 0; f < N; ++f) {
      if (!valid[static_cast<std::size_t>(f)] || !out[static_cast<std::size_t>(f)]) continue;
      const Iso& q = *poses[static_cast<std::size_t>(f)];
      const Iso& fit = *out[static_cast<std::size_t>(f)];
      const double e = std::max(geometry::axisAngleFromRotation(q.linear() * fit.linear().transpose()).norm() / outlierRotRad,
                                (q.translation() - fit.translation()).norm() / outlierTransM);
      robust[static_cast<std::size_t>(f)] = e < 1 ? std::pow(1 - e * e, 2) : 0.0;
    }
  }
  return out;
}

std::vector<PvFrameResult> PvPoseRefiner::refine(const std::vector<Iso>& raw, int begin, int end, const EvidenceFn& evidence,
                                                 const SceneDrawFn& draw, int threads, const std::function<void(int, int)>& progress,
                                                 const std::atomic<bool>* cancel) const {
  const auto& p = params_;
  const int N = static_cast<int>(raw.size());
  begin = std::clamp(begin, 0, N);
  end = std::clamp(end, begin, N);
  const int F = end - begin;
  std::vector<std::optional<Iso>> rawOpt(static_cast<std::size_t>(N));
  std::vector<double> ones(static_cast<std::size_t>(N), 1.0);
  for (int f = 0; f < N; ++f)
    if (validPose(raw[static_cast<std::size_t>(f)])) rawOpt[static_cast<std::size_t>(f)] = raw[static_cast<std::size_t>(f)];
  // The raw poses jitter independently per frame while the head moves smoothly: their
  // smoothed trajectory is the start and the prior of every frame.
  const auto prior = smooth(rawOpt, ones, p.smooth_radius, p.smooth_sigma, p.outlier_rot_deg * M_PI / 180, p.outlier_trans_m);

  std::vector<PvFrameResult> results(static_cast<std::size_t>(F));
  std::atomic<int> done{0};
  std::mutex progressMutex;
  // Both passes, refining and measuring, count towards one total.
  const auto reportDone = [&] {
    const int d = ++done;
    if (!progress) return;
    std::lock_guard lock(progressMutex);
    progress(d, 2 * F);
  };
  auto work = [&](int i) {
    {
      const int f = begin + i;
      auto& r = results[static_cast<std::size_t>(i)];
      const auto& pr = prior[static_cast<std::size_t>(f)];
      if (!pr) {
        r.world_from_cam = raw[static_cast<std::size_t>(f)];
        r.reason = "no valid raw pose within " + std::to_string(p.smooth_radius) + " frames";
      } else {
        try {
          const Iso& start = rawOpt[static_cast<std::size_t>(f)] ? *rawOpt[static_cast<std::size_t>(f)] : *pr;
          r = refineFrame(start, *pr, evidence(f), draw, f);
        } catch (const std::exception& e) {
          r = PvFrameResult{};
          r.world_from_cam = *pr;
          r.reason = e.what();
        }
      }
      reportDone();
    }
  };
  concurrency::parallelFor(F, threads, work, cancel);
  if (cancel && cancel->load()) return results;

  // The second smoothing (see PvRefineParams); a frame that kept its prior counts for little,
  // its neighbours' refined poses say more about it.
  std::vector<std::optional<Iso>> refined(static_cast<std::size_t>(F));
  std::vector<double> w(static_cast<std::size_t>(F));
  for (int i = 0; i < F; ++i) {
    const auto& r = results[static_cast<std::size_t>(i)];
    if (validPose(r.world_from_cam)) refined[static_cast<std::size_t>(i)] = r.world_from_cam;
    w[static_cast<std::size_t>(i)] = r.refined ? 1.0 : 0.1;
  }
  if (p.final_smooth_radius > 0) {
    const auto smoothed = smooth(refined, w, p.final_smooth_radius, p.final_smooth_sigma, p.outlier_rot_deg * M_PI / 180, p.outlier_trans_m);
    for (int i = 0; i < F; ++i)
      if (smoothed[static_cast<std::size_t>(i)]) results[static_cast<std::size_t>(i)].world_from_cam = *smoothed[static_cast<std::size_t>(i)];
  }
  // The quality of the poses that are written: measured again after the smoothing.
  auto measure = [&](int i) {
    {
      auto& r = results[static_cast<std::size_t>(i)];
      if (!validPose(r.world_from_cam)) return;
      try {
        const int f = begin + i;
        const auto cam = geometry::scaledCamera(pv_, p.scale, r.world_from_cam);
        std::tie(r.iou_after, r.edge_px_after) = measureAt(cam, prepare(evidence(f), {cam.width, cam.height}, p), draw, f, p);
      } catch (const std::exception&) {
      }
      reportDone();
    }
  };
  concurrency::parallelFor(F, threads, measure, cancel);
  return results;
}

}  // namespace hocap::hololens
