// The joint stage timed: JointRefiner (Ceres LM, three re-matchings) against the reference's
// schedule, Adam with lr 1e-3 for 50 steps, run on JointLoss, the very loss JointRefiner
// minimises, re-matched at every step as a per-step loss evaluation would be. The scene is the
// stand-in hand resting on a box, given sunk 5 mm into it and slightly off; one thread each.
#include "bench_joint.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>

#include "bench_entry.h"
#include "joint/joint_refiner.h"
#include "sdf/sdf_bake.h"
#include "synth/mesh_tools.h"
#include "synth/standin_hand.h"

namespace hocap::cli {
namespace {

using Clock = std::chrono::steady_clock;
using hands::Pose51;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

constexpr int kTrials = 6;
constexpr int kAdamSteps = 50;
constexpr double kAdamLr = 1e-3;

struct Scene {
  hands::ManoModel model;
  std::array<double, 10> betas{};
  Pose51 truth = Pose51::Zero();
  sdf::SdfGrid grid;
  Eigen::Isometry3d boxPose = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Vector3f> boxPoints, handPoints;
};

// A 6 cm box under the middle of the flat hand, its top 0.5 mm below the lowest vertex there,
// so that the truth touches without penetrating; the points are the exact surfaces.
Scene makeScene() {
  Scene s;
  s.model = synth::makeStandinHand(hands::HandSide::Right);
  const auto out = hands::forward(s.model, s.truth, s.betas);
  const auto box = synth::makeBox(Eigen::Vector3d(0.06, 0.06, 0.06));
  s.grid = sdf::bakeSdf(box);
  const Eigen::Vector3d centre = out.vertices.colwise().mean().transpose();
  double lowest = 1e9;
  for (Eigen::Index v = 0; v < out.vertices.rows(); ++v)
    if (std::abs(out.vertices(v, 0) - centre.x()) < 0.03 && std::abs(out.vertices(v, 2) - centre.z()) < 0.03) lowest = std::min(lowest, out.vertices(v, 1));
  s.boxPose.translation() = Eigen::Vector3d(centre.x(), lowest - 0.0305, centre.z());
  for (const auto& p : box.vertices) s.boxPoints.push_back((s.boxPose * p.cast<double>()).cast<float>());
  for (Eigen::Index v = 0; v < out.vertices.rows(); ++v) s.handPoints.push_back(out.vertices.row(v).transpose().cast<float>());
  return s;
}

struct Outcome {
  double penetrationMm = 0, translationMm = 0;
};

Outcome outcomeOf(const Scene& s, const Pose51& hand, const Eigen::Isometry3d& box) {
  const auto posed = hands::forward(s.model, hand, s.betas);
  std::vector<Eigen::Vector3d> vertices;
  for (Eigen::Index v = 0; v < posed.vertices.rows(); ++v) vertices.push_back(posed.vertices.row(v).transpose());
  return {1000 * joint::penetrationDepth(vertices, {&s.grid}, {box}), 1000 * (hand.tail<3>() - s.truth.tail<3>()).norm()};
}

// The reference's optimiser: Adam (beta1 0.9, beta2 0.999, eps 1e-8) in the tangent space.
Outcome adam(const Scene& s, const std::vector<joint::ObjectInput>& objects, const std::vector<joint::HandInput>& handsIn) {
  joint::JointLoss loss(joint::JointParams{}, objects, handsIn);
  const auto n = static_cast<std::size_t>(loss.tangentSize());
  std::vector<double> g(n), m(n, 0.0), v(n, 0.0), step(n);
  for (int it = 1; it <= kAdamSteps; ++it) {
    if (it > 1) loss.rematch();
    loss.evaluate(&g);
    const double c1 = 1 - std::pow(0.9, it), c2 = 1 - std::pow(0.999, it);
    for (std::size_t i = 0; i < n; ++i) {
      m[i] = 0.9 * m[i] + 0.1 * g[i];
      v[i] = 0.999 * v[i] + 0.001 * g[i] * g[i];
      step[i] = -kAdamLr * (m[i] / c1) / (std::sqrt(v[i] / c2) + 1e-8);
    }
    loss.step(step);
  }
  return outcomeOf(s, loss.hands()[0], loss.objects()[0]);
}

std::string mm(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", x);
  return b;
}

}  // namespace

std::vector<nlohmann::json> benchJointRefine() {
  const Scene s = makeScene();
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0, 1);
  const joint::JointRefiner refiner;
  double oursS = 0, adamS = 0;
  Outcome given, ours, base;
  for (int trial = 0; trial < kTrials; ++trial) {
    // Sunk 5 mm, and a little off otherwise: 1 mm sideways, 1 degree, a touch of finger bend.
    Pose51 input = s.truth;
    input[49] -= 0.005;
    input[48] += 0.001 * g(rng);
    input[50] += 0.001 * g(rng);
    for (int i = 0; i < 3; ++i) input[i] += (M_PI / 180) * g(rng) / std::sqrt(3.0);
    for (int i = 3; i < 48; ++i) input[i] += 0.02 * g(rng);
    const std::vector<joint::ObjectInput> objects{{"box", &s.grid, s.boxPose, std::nullopt, s.boxPoints, false}};
    const std::vector<joint::HandInput> handsIn{{0, &s.model, s.betas, input, std::nullopt, s.handPoints, {}}};
    const Outcome in = outcomeOf(s, input, s.boxPose);
    given.penetrationMm += in.penetrationMm / kTrials;
    given.translationMm += in.translationMm / kTrials;

    auto t = Clock::now();
    const auto r = refiner.refine(objects, handsIn);
    oursS += since(t);
    if (!r.ok) throw std::runtime_error("joint-refine bench: " + r.reason);
    const Outcome o = outcomeOf(s, r.hands[0], r.objects[0]);
    ours.penetrationMm += o.penetrationMm / kTrials;
    ours.translationMm += o.translationMm / kTrials;

    t = Clock::now();
    const Outcome b = adam(s, objects, handsIn);
    adamS += since(t);
    base.penetrationMm += b.penetrationMm / kTrials;
    base.translationMm += b.translationMm / kTrials;
  }
  const std::string notes = "stand-in hand (778 vertices as its points) on a 6 cm box (its " + std::to_string(s.boxPoints.size()) +
                            " vertices), given sunk 5 mm and 1 mm / 1 deg off, " + std::to_string(kTrials) +
                            " trials, one thread; means: given penetration " + mm(given.penetrationMm) + " mm, hand translation error " +
                            mm(given.translationMm) + " mm; ours -> penetration " + mm(ours.penetrationMm) + " mm, translation error " +
                            mm(ours.translationMm) + " mm; Adam -> penetration " + mm(base.penetrationMm) + " mm, translation error " +
                            mm(base.translationMm) + " mm (same loss as ours, re-matched every step)";
  return {benchEntry("joint-refine", "frames/s", kTrials / oursS, "Adam lr 1e-3, 50 steps (reference schedule)", kTrials / adamS, notes,
                     false)};
}

}  // namespace hocap::cli
