// The MANO fit's bench entries, on the stand-in hand (MANO's files are licensed). The
// reference fits a sequence with 10,000 Adam steps over all its frames at once, so each frame
// costs 10,000 gradient evaluations of its objective: that is the baseline, run here on the
// same inputs (keypoints) or timed per evaluation and scaled (surface, where running it would
// take minutes).
#include "bench_hands_fit.h"

#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <unistd.h>

#include "bench_entry.h"
#include "hands/mano_fitter.h"
#include "hands/mano_joints.h"
#include "hands/mano_surface.h"
#include "synth/standin_hand.h"

namespace hocap::cli {
namespace {

using Clock = std::chrono::steady_clock;
using hands::Pose51;
using Targets = std::array<Eigen::Vector3d, 21>;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

nlohmann::json entry(const std::string& name, const std::string& unit, double ours, const std::string& baseline, double base,
                     const std::string& notes, bool higherIsBetter) {
  const double ratio = higherIsBetter ? (base > 0 ? ours / base : 0) : (ours > 0 ? base / ours : 0);
  return {{"name", name}, {"unit", unit}, {"ours", ours}, {"baseline", {{"name", baseline}, {"value", base}}}, {"ratio", ratio}, {"notes", notes}};
}


struct Frame {
  Pose51 truth, start;
  Targets exact, targets;
  std::vector<Eigen::Vector3f> points;
};

// A sequence-like stream: a random grasp moving smoothly, keypoints with 2 mm noise, each fit
// warm-started from the previous frame's truth nudged (as the previous frame's fit would be).
std::vector<Frame> makeFrames(const hands::ManoModel& m, const std::array<double, 10>& betas, int n, int points, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  Pose51 pose = Pose51::Zero();
  pose.head<3>() = Eigen::Vector3d(0.3, -1.2, 0.4);
  pose.segment<45>(3) = synth::graspCoefficients(m, 0.5, 0.2, 0.5);
  pose.tail<3>() = Eigen::Vector3d(0.05, -0.1, 0.7);
  std::vector<Frame> frames;
  for (int i = 0; i < n; ++i) {
    Frame f;
    f.start = pose;
    for (int k = 0; k < 3; ++k) pose[k] += 0.02 * g(rng);
    for (int k = 3; k < 48; ++k) pose[k] += 0.03 * g(rng);
    for (int k = 48; k < 51; ++k) pose[k] += 0.003 * g(rng);
    f.truth = pose;
    const auto out = hands::forward(m, pose, betas);
    for (int j = 0; j < 21; ++j) {
      f.exact[static_cast<std::size_t>(j)] = out.joints21.row(j).transpose();
      f.targets[static_cast<std::size_t>(j)] = f.exact[static_cast<std::size_t>(j)] + 0.002 / std::sqrt(3.0) * Eigen::Vector3d(g(rng), g(rng), g(rng));
    }
    // Surface points, area-weighted on the true mesh (as a depth camera samples it), 1 mm noise.
    std::vector<double> cdf;
    double total = 0;
    for (int fi = 0; fi < m.faces.rows(); ++fi) {
      const Eigen::Vector3d a = out.vertices.row(m.faces(fi, 0)).transpose();
      total += 0.5 * (out.vertices.row(m.faces(fi, 1)).transpose() - a).cross(out.vertices.row(m.faces(fi, 2)).transpose() - a).norm();
      cdf.push_back(total);
    }
    std::uniform_real_distribution<double> uni(0, 1);
    for (int p = 0; p < points; ++p) {
      const int fi = static_cast<int>(std::lower_bound(cdf.begin(), cdf.end(), uni(rng) * total) - cdf.begin());
      double u = uni(rng), v = uni(rng);
      if (u + v > 1) u = 1 - u, v = 1 - v;
      const Eigen::Vector3d a = out.vertices.row(m.faces(fi, 0)).transpose(), b = out.vertices.row(m.faces(fi, 1)).transpose(),
                            c = out.vertices.row(m.faces(fi, 2)).transpose();
      f.points.push_back((a + u * (b - a) + v * (c - a) + 0.001 * Eigen::Vector3d(g(rng), g(rng), g(rng)) / std::sqrt(3.0)).cast<float>());
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

double mpjpe(const hands::ManoJointsModel& jm, const Pose51& pose, const Targets& exact) {
  double j[63], s = 0;
  hands::manoJoints(jm, pose.data(), j);
  for (int i = 0; i < 21; ++i) s += (Eigen::Vector3d(j[3 * i], j[3 * i + 1], j[3 * i + 2]) - exact[static_cast<std::size_t>(i)]).norm();
  return s / 21;
}

// The reference's optimiser on the keypoint objective (eq. 7 + eq. 4, mm^2): Adam, lr 1e-3
// (0.01 for translation's metres would be 1 cm steps), gradients by forward-mode Jets.
Pose51 adamFit(const hands::ManoJointsModel& jm, const Targets& targets, const Pose51& start, int steps, double lambda2) {
  using Jet = ceres::Jet<double, 51>;
  Pose51 x = start;
  Eigen::Matrix<double, 51, 1> m1 = Eigen::Matrix<double, 51, 1>::Zero(), m2 = m1;
  const double b1 = 0.9, b2 = 0.999, lr = 1e-3, eps = 1e-8;
  for (int t = 1; t <= steps; ++t) {
    Jet p[51], j[63];
    for (int k = 0; k < 51; ++k) p[k] = Jet(x[k], k);
    hands::manoJoints(jm, p, j);
    Jet loss(0);
    for (int i = 0; i < 21; ++i)
      for (int a = 0; a < 3; ++a) {
        const Jet d = 1000.0 * (j[3 * i + a] - targets[static_cast<std::size_t>(i)][a]);
        loss += d * d / 21.0;
      }
    for (int c = 0; c < 45; ++c) loss += lambda2 * p[3 + c] * p[3 + c];
    const Eigen::Matrix<double, 51, 1> grad = loss.v;
    m1 = b1 * m1 + (1 - b1) * grad;
    m2 = b2 * m2 + (1 - b2) * grad.cwiseProduct(grad);
    const double c1 = 1 - std::pow(b1, t), c2 = 1 - std::pow(b2, t);
    x -= lr * (m1 / c1).cwiseQuotient(((m2 / c2).cwiseSqrt().array() + eps).matrix());
  }
  return x;
}

std::vector<nlohmann::json> benchFits(const hands::ManoModel& model) {
  const std::array<double, 10> betas{0.5, -0.3, 0.4, 0.2, -0.2, 0.1, 0.0, 0.3, -0.1, 0.2};
  std::mt19937_64 rng(21);
  const int frames = 300;
  const auto stream = makeFrames(model, betas, frames, 2000, rng);
  const hands::ManoFitter fitter(model);
  const auto jm = hands::makeManoJointsModel(model, betas);

  // Pass (a), warm started.
  double oursErr = 0;
  int iterations = 0;
  auto t = Clock::now();
  for (const auto& f : stream) {
    const auto r = fitter.fitKeypoints(f.targets, [] { std::array<double, 21> w; w.fill(1); return w; }(), f.start, betas, f.start);
    oursErr += mpjpe(jm, r.pose51, f.exact);
    iterations += r.iterations;
  }
  const double oursFps = frames / since(t);
  oursErr /= frames;

  // The reference's 10,000 Adam steps, on the first frames of the same stream.
  const int adamFrames = 2, adamSteps = 10000;
  double adamErr = 0, ourSame = 0;
  t = Clock::now();
  for (int i = 0; i < adamFrames; ++i) adamErr += mpjpe(jm, adamFit(jm, stream[static_cast<std::size_t>(i)].targets, stream[static_cast<std::size_t>(i)].start, adamSteps, 1e-3), stream[static_cast<std::size_t>(i)].exact);
  const double adamFps = adamFrames / since(t);
  adamErr /= adamFrames;
  for (int i = 0; i < adamFrames; ++i) {
    std::array<double, 21> w;
    w.fill(1);
    const auto& f = stream[static_cast<std::size_t>(i)];
    ourSame += mpjpe(jm, fitter.fitKeypoints(f.targets, w, f.start, betas, f.start).pose51, f.exact);
  }
  ourSame /= adamFrames;

  std::vector<nlohmann::json> out;
  out.push_back(entry("mano-fit-keypoints", "fits/s", oursFps, "Adam, 10,000 steps per frame (the reference's schedule)", adamFps,
                      "stand-in MANO, " + std::to_string(frames) + " frames warm started from the previous frame, 2 mm keypoint noise; ours " +
                          fixed(double(iterations) / frames, 1) + " LM iterations, MPJPE " + fixed(1000 * oursErr) + " mm; on the " +
                          std::to_string(adamFrames) + " frames Adam ran: Adam " + fixed(1000 * adamErr) + " mm, ours " + fixed(1000 * ourSame) +
                          " mm; one core",
                      true));

  // Pass (b), 2000 points, started from pass (a).
  const int surfaceFrames = 40;
  std::vector<Pose51> starts;
  for (int i = 0; i < surfaceFrames; ++i) {
    std::array<double, 21> w;
    w.fill(1);
    const auto& f = stream[static_cast<std::size_t>(i)];
    starts.push_back(fitter.fitKeypoints(f.targets, w, f.start, betas, f.start).pose51);
  }
  double vertA = 0, vertB = 0;
  int surfIterations = 0;
  t = Clock::now();
  std::vector<Pose51> results;
  for (int i = 0; i < surfaceFrames; ++i) {
    std::array<double, 21> w;
    w.fill(1);
    const auto& f = stream[static_cast<std::size_t>(i)];
    const auto r = fitter.fitWithSurface(f.targets, w, f.points, starts[static_cast<std::size_t>(i)], betas, f.start);
    surfIterations += r.iterations;
    results.push_back(r.pose51);
  }
  const double surfFps = surfaceFrames / since(t);
  for (int i = 0; i < surfaceFrames; ++i) {
    const auto truth = hands::forward(model, stream[static_cast<std::size_t>(i)].truth, betas).vertices;
    vertA += (hands::forward(model, starts[static_cast<std::size_t>(i)], betas).vertices - truth).rowwise().norm().mean() / surfaceFrames;
    vertB += (hands::forward(model, results[static_cast<std::size_t>(i)], betas).vertices - truth).rowwise().norm().mean() / surfaceFrames;
  }
  // The baseline's cost per frame: 10,000 evaluations of the same surface residuals and their
  // gradient (timed here on 20), as Adam needs one per step.
  const hands::ManoSurfaceModel surface(model);
  const auto shaped = hands::shapeMano(model, betas);
  hands::RowMatrixX3<double> posed;
  std::vector<int> all(hands::kManoVertices);
  for (int v = 0; v < hands::kManoVertices; ++v) all[static_cast<std::size_t>(v)] = v;
  hands::posedVertices(surface, shaped, starts[0].data(), all, posed, nullptr);
  const hands::PosedSurface mesh(surface, posed);
  std::vector<hands::SurfaceMatch> matches;
  for (const auto& p : stream[0].points) {
    const auto hit = mesh.closest(p.cast<double>());
    if (hit.found) matches.push_back({p.cast<double>(), hit.normal, hit.vertex, hit.barycentric, 1.0 / 2000});
  }
  std::unique_ptr<ceres::CostFunction> cost(hands::makeSurfacePointsCost(surface, shaped, matches));
  std::vector<double> residuals(matches.size()), jacobian(matches.size() * 51);
  const double* params[] = {starts[0].data()};
  double* jacs[] = {jacobian.data()};
  const int evals = 20;
  t = Clock::now();
  for (int i = 0; i < evals; ++i) cost->Evaluate(params, residuals.data(), jacs);
  const double perEval = since(t) / evals;
  out.push_back(entry("mano-fit-surface", "fits/s", surfFps, "Adam, 10,000 gradient steps per frame (scaled from " + std::to_string(evals) + " timed evaluations)",
                      1.0 / (10000 * perEval),
                      "stand-in MANO, 2000 hand points (1 mm noise) + keypoints (2 mm), " + std::to_string(surfaceFrames) + " frames started from pass (a); " +
                          fixed(double(surfIterations) / surfaceFrames, 1) + " LM iterations in 3 re-matchings; mean vertex error " + fixed(1000 * vertA) +
                          " mm after pass (a), " + fixed(1000 * vertB) + " mm after pass (b); baseline's gradients analytic (ours), " +
                          fixed(1e3 * perEval, 3) + " ms each; one core",
                      true));
  return out;
}

nlohmann::json benchLoad(const hands::ManoModel& model) {
  const auto dir = std::filesystem::temp_directory_path() / ("hocap-bench-mano-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto file = dir / "MANO_RIGHT.pkl";
  synth::writeManoPickle(file, model);
  const int runs = 10;
  auto t = Clock::now();
  for (int i = 0; i < runs; ++i) (void)hands::loadManoModel(file, hands::HandSide::Right);
  const double oursMs = 1000 * since(t) / runs;
  // Python's own unpickler with numpy (what manopth does), timed inside the interpreter.
  double pythonMs = 0;
  const std::string cmd = "/usr/bin/python3 -c \"import pickle,time,numpy;t=time.perf_counter();[pickle.load(open('" + file.string() +
                          "','rb'),encoding='latin1') for _ in range(10)];print((time.perf_counter()-t)*100)\" 2>/dev/null";
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    char buf[128] = {0};
    if (std::fgets(buf, sizeof buf, p)) pythonMs = std::atof(buf);
    ::pclose(p);
  }
  const auto size = std::filesystem::file_size(file);
  std::filesystem::remove_all(dir);
  return entry("mano-load", "ms", oursMs, pythonMs > 0 ? "python3 pickle.load with numpy (manopth's way)" : "python3 with numpy unavailable", pythonMs,
               "stand-in MANO_RIGHT.pkl written by writeManoPickle, " + std::to_string(size / 1024) + " KiB, mean of " + std::to_string(runs) +
                   " loads with every shape checked",
               false);
}

}  // namespace

std::vector<nlohmann::json> benchManoFit() {
  const auto model = synth::makeStandinHand(hands::HandSide::Right);
  auto out = benchFits(model);
  out.push_back(benchLoad(model));
  return out;
}

}  // namespace hocap::cli
