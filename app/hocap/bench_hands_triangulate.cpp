// The hand-triangulate stage timed: KeypointTriangulator per joint against the reference's
// scheme done with OpenCV (a DLT per view pair with cv::triangulatePoints over a hand's 21
// joints at once, then per joint the pair's point most views agree with, no refinement). Both
// run on one thread, on the same synthetic detections, in the same run.
#include "bench_hands_triangulate.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <random>
#include <string>

#include "bench_entry.h"
#include "hands/keypoint_triangulator.h"

namespace hocap::cli {
namespace {

constexpr int kViews = 8, kHands = 2, kJoints = 21, kFrames = 1000;
// A hand detector's usual failings: pixel noise, a few joints far off, some joints not given.
constexpr double kNoisePx = 3, kOutlierPx = 30, kOutlierRate = 0.025, kMissingRate = 0.1;
constexpr double kInlierPx = 14;  // the reference's threshold, for both

using Clock = std::chrono::steady_clock;

struct HandDetection {
  std::array<Eigen::Vector2d, kJoints> pixel;
  std::array<bool, kJoints> seen;
};

struct Frame {
  std::array<std::array<Eigen::Vector3d, kJoints>, kHands> truth;
  std::array<std::array<HandDetection, kViews>, kHands> detections;
};

// HO-Cap's rig in miniature: a ring above the table, 0.6 to 1 m from its centre, aimed at it.
std::vector<geometry::PinholeCamera> ringCameras(const Eigen::Vector3d& centre) {
  std::vector<geometry::PinholeCamera> cams;
  for (int k = 0; k < kViews; ++k) {
    const double a = 2 * M_PI * k / kViews, r = 0.55 + 0.175 * (k % 3), h = 0.3 + 0.1 * (k % 2);
    const Eigen::Vector3d eye = centre + Eigen::Vector3d(r * std::cos(a), r * std::sin(a), h);
    const Eigen::Vector3d z = (centre - eye).normalized();
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
    geometry::PinholeCamera c;
    c.K << 600, 0, 320, 0, 600, 240, 0, 0, 1;
    c.width = 640;
    c.height = 480;
    c.world_from_cam.linear() << x, z.cross(x), z;
    c.world_from_cam.translation() = eye;
    cams.push_back(c);
  }
  return cams;
}

std::vector<Frame> makeFrames(const std::vector<geometry::PinholeCamera>& cams, const Eigen::Vector3d& centre) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> box(-0.15, 0.15), uni(0, 1), turn(0, 2 * M_PI);
  std::normal_distribution<double> noise(0, kNoisePx);
  std::vector<Frame> frames(kFrames);
  for (auto& f : frames)
    for (int h = 0; h < kHands; ++h)
      for (int j = 0; j < kJoints; ++j) {
        const Eigen::Vector3d X = centre + Eigen::Vector3d(box(rng), box(rng), box(rng));
        f.truth[h][j] = X;
        for (int v = 0; v < kViews; ++v) {
          auto& d = f.detections[h][v];
          const auto& cam = cams[static_cast<std::size_t>(v)];
          const auto p = cam.projectWorld(X);
          d.seen[j] = p && cam.inFrustum(X) && uni(rng) >= kMissingRate;
          d.pixel[j] = Eigen::Vector2d::Zero();
          if (!d.seen[j]) continue;
          d.pixel[j] = p->head<2>() + Eigen::Vector2d(noise(rng), noise(rng));
          if (uni(rng) < kOutlierRate) {
            const double t = turn(rng);
            d.pixel[j] += kOutlierPx * Eigen::Vector2d(std::cos(t), std::sin(t));
          }
        }
      }
  return frames;
}

// One method's points for every joint of every hand of every frame, and its time.
struct Run {
  double seconds = 1e300;
  std::vector<Eigen::Vector3d> points;
  std::vector<char> ok;
};

std::size_t slot(std::size_t frame, int hand, int joint) {
  return (frame * kHands + static_cast<std::size_t>(hand)) * kJoints + static_cast<std::size_t>(joint);
}

void runOurs(const hands::KeypointTriangulator& triangulator, const std::vector<Frame>& frames, Run& run) {
  run.points.assign(frames.size() * kHands * kJoints, Eigen::Vector3d::Zero());
  run.ok.assign(run.points.size(), 0);
  std::vector<hands::Observation> obs;
  obs.reserve(kViews);
  const auto t = Clock::now();
  for (std::size_t i = 0; i < frames.size(); ++i)
    for (int h = 0; h < kHands; ++h)
      for (int j = 0; j < kJoints; ++j) {
        obs.clear();
        for (int v = 0; v < kViews; ++v) {
          const auto& d = frames[i].detections[h][v];
          if (d.seen[j]) obs.push_back({v, d.pixel[j]});
        }
        const auto p = triangulator.triangulate(obs);
        run.points[slot(i, h, j)] = p.point;
        run.ok[slot(i, h, j)] = p.ok;
      }
  run.seconds = std::min(run.seconds, std::chrono::duration<double>(Clock::now() - t).count());
}

void runBaseline(const std::vector<geometry::PinholeCamera>& cams, const std::vector<Frame>& frames, Run& run) {
  run.points.assign(frames.size() * kHands * kJoints, Eigen::Vector3d::Zero());
  run.ok.assign(run.points.size(), 0);
  std::vector<Eigen::Matrix<double, 3, 4>> P;
  std::vector<cv::Mat> Pcv;
  for (const auto& c : cams) {
    P.push_back(c.projectionMatrix());
    cv::Mat m(3, 4, CV_64F);
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 4; ++k) m.at<double>(r, k) = P.back()(r, k);
    Pcv.push_back(m);
  }
  std::vector<cv::Mat> pixels(kViews);
  for (auto& m : pixels) m.create(2, kJoints, CV_64F);
  cv::Mat X4;
  const double limit2 = kInlierPx * kInlierPx;
  const auto t = Clock::now();
  for (std::size_t i = 0; i < frames.size(); ++i)
    for (int h = 0; h < kHands; ++h) {
      const auto& det = frames[i].detections[h];
      for (int v = 0; v < kViews; ++v)
        for (int j = 0; j < kJoints; ++j) {
          pixels[static_cast<std::size_t>(v)].at<double>(0, j) = det[static_cast<std::size_t>(v)].pixel[j].x();
          pixels[static_cast<std::size_t>(v)].at<double>(1, j) = det[static_cast<std::size_t>(v)].pixel[j].y();
        }
      std::array<int, kJoints> bestInliers{};
      std::array<double, kJoints> bestError{};
      for (int a = 0; a < kViews; ++a)
        for (int b = a + 1; b < kViews; ++b) {
          const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
          cv::triangulatePoints(Pcv[ua], Pcv[ub], pixels[ua], pixels[ub], X4);
          for (int j = 0; j < kJoints; ++j) {
            if (!det[ua].seen[j] || !det[ub].seen[j]) continue;
            const double w = X4.at<double>(3, j);
            const Eigen::Vector3d X(X4.at<double>(0, j) / w, X4.at<double>(1, j) / w, X4.at<double>(2, j) / w);
            int inliers = 0;
            double sum = 0;
            for (int v = 0; v < kViews; ++v) {
              if (!det[static_cast<std::size_t>(v)].seen[j]) continue;
              const Eigen::Vector3d x = P[static_cast<std::size_t>(v)] * X.homogeneous();
              if (x.z() <= 0) continue;
              const double e2 = (x.head<2>() / x.z() - det[static_cast<std::size_t>(v)].pixel[j]).squaredNorm();
              if (e2 <= limit2) ++inliers, sum += std::sqrt(e2);
            }
            const double error = inliers ? sum / inliers : 0;
            if (inliers > bestInliers[j] || (inliers == bestInliers[j] && inliers > 0 && error < bestError[j])) {
              bestInliers[j] = inliers, bestError[j] = error;
              run.points[slot(i, h, j)] = X;
            }
          }
        }
      for (int j = 0; j < kJoints; ++j) run.ok[slot(i, h, j)] = bestInliers[j] >= 2;
    }
  run.seconds = std::min(run.seconds, std::chrono::duration<double>(Clock::now() - t).count());
}

struct Accuracy {
  double medianMm = 0, p95Mm = 0, okShare = 0;
};

Accuracy accuracy(const Run& run, const std::vector<Frame>& frames) {
  std::vector<double> mm;
  for (std::size_t i = 0; i < frames.size(); ++i)
    for (int h = 0; h < kHands; ++h)
      for (int j = 0; j < kJoints; ++j)
        if (run.ok[slot(i, h, j)]) mm.push_back(1000 * (run.points[slot(i, h, j)] - frames[i].truth[h][j]).norm());
  if (mm.empty()) return {};
  std::sort(mm.begin(), mm.end());
  return {mm[mm.size() / 2], mm[mm.size() * 95 / 100], static_cast<double>(mm.size()) / static_cast<double>(run.ok.size())};
}


}  // namespace

std::vector<nlohmann::json> benchTriangulation() {
  const Eigen::Vector3d centre(0, 0, 0.15);
  const auto cams = ringCameras(centre);
  const auto frames = makeFrames(cams, centre);
  const hands::KeypointTriangulator triangulator(cams);
  Run ours, base;
  // Best of three: the machine is shared, and the least disturbed pass is the one to compare.
  for (int pass = 0; pass < 3; ++pass) {
    runOurs(triangulator, frames, ours);
    runBaseline(cams, frames, base);
  }
  const Accuracy ao = accuracy(ours, frames), ab = accuracy(base, frames);
  const std::string baseline = "OpenCV triangulatePoints per view pair, most views within 14 px";
  const std::string notes = std::to_string(kFrames) + " frames, " + std::to_string(kHands) + " hands x " + std::to_string(kJoints) +
                            " joints, " + std::to_string(kViews) + " cameras 640x480 in a ring 0.6-1 m away; detections " +
                            fixed(kNoisePx, 0) + " px noise, " + fixed(100 * kOutlierRate, 1) + "% outliers of " +
                            fixed(kOutlierPx, 0) + " px, " + fixed(100 * kMissingRate, 0) +
                            "% joints missing per view; one thread, best of 3; 3D error against the truth: ours median " +
                            fixed(ao.medianMm, 2) + " mm (95th percentile " + fixed(ao.p95Mm, 2) + " mm, " +
                            fixed(100 * ao.okShare, 1) + "% of joints), baseline median " + fixed(ab.medianMm, 2) + " mm (95th " +
                            fixed(ab.p95Mm, 2) + " mm, " + fixed(100 * ab.okShare, 1) + "%)";
  const double n = static_cast<double>(kFrames);
  return {benchEntry("hand-triangulation", "frames/s", n / ours.seconds, baseline, n / base.seconds, notes, false),
          benchEntry("hand-triangulation-error", "mm", ao.medianMm, baseline, ab.medianMm, "median 3D joint error; " + notes)};
}

}  // namespace hocap::cli
