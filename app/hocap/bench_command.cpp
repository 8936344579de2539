// `hocap bench [--only NAME] [--json]`: the heavy stages timed, each next to what a user would
// otherwise use, measured in the same run on the same input (architecture.md's bench shape).
#include <chrono>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>

#include "bench_hands_fit.h"
#include "bench_hands_triangulate.h"
#include "bench_hololens.h"
#include "bench_qa.h"
#include "bench_import_bag.h"
#include "bench_joint.h"
#include "bench_landmarks.h"
#include "bench_segmentation.h"
#include "commands.h"
#include "geometry/se3.h"
#include "io/format_error.h"
#include "io/mesh_io.h"
#include "objects/icp_baseline.h"
#include "objects/sdf_tracker.h"
#include "sdf/sdf_bake.h"
#include "synth/mesh_tools.h"
#include "synth/object_catalog.h"

namespace hocap::cli {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

nlohmann::json entry(const std::string& name, const std::string& unit, double ours, const std::string& baseline, double base,
                     const std::string& notes, bool lowerIsBetter = true) {
  return {{"name", name}, {"unit", unit}, {"ours", ours}, {"baseline", {{"name", baseline}, {"value", base}}},
          {"ratio", lowerIsBetter ? base / ours : ours / base}, {"notes", notes}};
}

// Points on the mesh surface (area-weighted), with Gaussian noise along the normal.
std::vector<Eigen::Vector3f> surfaceSamples(const io::TriangleMesh& m, int n, double noise, std::mt19937_64& rng) {
  std::vector<double> cdf;
  double total = 0;
  for (const auto& f : m.faces) {
    const Eigen::Vector3f a = m.vertices[static_cast<std::size_t>(f[0])];
    total += 0.5 * (m.vertices[static_cast<std::size_t>(f[1])] - a).cross(m.vertices[static_cast<std::size_t>(f[2])] - a).norm();
    cdf.push_back(total);
  }
  std::uniform_real_distribution<double> uni(0, 1);
  std::normal_distribution<double> g(0, noise);
  std::vector<Eigen::Vector3f> out;
  for (int i = 0; i < n; ++i) {
    const auto it = std::lower_bound(cdf.begin(), cdf.end(), uni(rng) * total);
    const auto& f = m.faces[static_cast<std::size_t>(it - cdf.begin())];
    double u = uni(rng), v = uni(rng);
    if (u + v > 1) u = 1 - u, v = 1 - v;
    const Eigen::Vector3d a = m.vertices[static_cast<std::size_t>(f[0])].cast<double>(), b = m.vertices[static_cast<std::size_t>(f[1])].cast<double>(),
                          c = m.vertices[static_cast<std::size_t>(f[2])].cast<double>();
    const Eigen::Vector3d n3 = (b - a).cross(c - a).normalized();
    out.push_back((a + u * (b - a) + v * (c - a) + g(rng) * n3).cast<float>());
  }
  return out;
}

struct PoseError {
  double deg, mm;
};
PoseError error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return {geometry::rotationAngle(a.linear(), b.linear()) * 180 / M_PI, (a.translation() - b.translation()).norm() * 1000};
}

nlohmann::json benchSdfBake(const io::TriangleMesh& mesh, const std::string& meshName) {
  sdf::BakeOptions ours;
  auto t = Clock::now();
  const auto grid = sdf::bakeSdf(mesh, ours);
  const double oursS = since(t);
  // The plain exact bake: every voxel's exact distance, one thread.
  sdf::BakeOptions plain = ours;
  plain.band = 1e9;
  plain.threads = 1;
  t = Clock::now();
  const auto exact = sdf::bakeSdf(mesh, plain);
  const double plainS = since(t);
  double worst = 0;
  for (std::size_t i = 0; i < grid.values.size(); ++i)
    if (std::abs(exact.values[i]) < ours.band) worst = std::max(worst, double(std::abs(grid.values[i] - exact.values[i])));
  return entry("sdf-bake", "s", oursS, "exact bake, 1 thread", plainS,
               meshName + ", " + std::to_string(mesh.vertices.size()) + " vertices, 2 mm voxels, " + std::to_string(grid.values.size()) +
                   " voxels; max difference to exact within the band " + std::to_string(worst * 1000) + " mm");
}

nlohmann::json benchSdfSample(const sdf::SdfGrid& grid) {
  const std::size_t n = 5'000'000;
  std::mt19937_64 rng(3);
  std::vector<Eigen::Vector3d> pts(n);
  for (auto& p : pts)
    for (int k = 0; k < 3; ++k)
      p[k] = grid.origin[k] + std::uniform_real_distribution<double>(0, grid.voxel * (grid.dims[k] - 1))(rng);
  auto t = Clock::now();
  double sink = 0;
  for (const auto& p : pts) sink += grid.sample(p);
  const double s = since(t);
  // Memory bandwidth: a large copy, the ceiling for a sampler bound by memory.
  std::vector<char> a(256u << 20, 1), b(256u << 20);
  t = Clock::now();
  for (int r = 0; r < 4; ++r) std::memcpy(b.data(), a.data(), a.size());
  const double copyS = since(t);
  const double bandwidth = 2.0 * 4 * static_cast<double>(a.size()) / copyS / 1e9;  // read + write
  const double samplesPerS = static_cast<double>(n) / s;
  const double touched = samplesPerS * 8 * sizeof(float) / 1e9;  // 8 corners per trilinear sample
  return {{"name", "sdf-sample"}, {"unit", "Msamples/s"}, {"ours", samplesPerS / 1e6},
          {"baseline", {{"name", "memory bandwidth (GB/s, memcpy)"}, {"value", bandwidth}}},
          {"ratio", touched / bandwidth},
          {"notes", "trilinear, one thread, random points in the grid; ratio = bytes of corners read per second / measured bandwidth (" +
                        std::to_string(touched) + " GB/s); checksum " + std::to_string(sink)}};
}

std::vector<nlohmann::json> benchTracker(const io::TriangleMesh& mesh, const sdf::SdfGrid& grid, const std::string& meshName) {
  std::mt19937_64 rng(11);
  const int trials = 30;
  double oursS = 0, icpS = 0;
  int iterations = 0;
  std::vector<PoseError> oursE, icpE;
  for (int trial = 0; trial < trials; ++trial) {
    std::normal_distribution<double> g(0, 1);
    Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
    truth.linear() = geometry::rotationFromAxisAngle(Eigen::Vector3d(g(rng), g(rng), g(rng)));
    truth.translation() = Eigen::Vector3d(0.05 * trial / trials, -0.02, 0.1);
    auto points = surfaceSamples(mesh, 10000, 0.001, rng);
    for (auto& p : points) p = (truth * p.cast<double>()).cast<float>();
    // 5 degrees and 1 cm off.
    Eigen::Isometry3d start = truth;
    const Eigen::Vector3d axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    start.linear() = Eigen::AngleAxisd(5 * M_PI / 180, axis) * truth.linear();
    start.translation() += 0.01 * Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    objects::SdfTracker tracker(grid);
    auto t = Clock::now();
    const auto r = tracker.track(points, start, std::nullopt);
    oursS += since(t);
    iterations += r.iterations;
    oursE.push_back(error(r.world_from_object, truth));
    t = Clock::now();
    const auto icp = objects::pointToPlaneIcp(points, mesh, start);
    icpS += since(t);
    icpE.push_back(error(icp.world_from_object, truth));
  }
  auto mean = [](const std::vector<PoseError>& e, bool deg) {
    double s = 0;
    for (const auto& x : e) s += deg ? x.deg : x.mm;
    return s / static_cast<double>(e.size());
  };
  const std::string notes = meshName + ", 10k points with 1 mm noise, started 5 deg / 1 cm off, " + std::to_string(trials) +
                            " trials; SdfTracker " + std::to_string(iterations / trials) + " LM iterations per frame";
  return {entry("sdf-tracker-time", "ms/frame", 1000 * oursS / trials, "PCL point-to-plane ICP", 1000 * icpS / trials, notes),
          entry("sdf-tracker-rotation-error", "deg", mean(oursE, true), "PCL point-to-plane ICP", mean(icpE, true), notes),
          entry("sdf-tracker-translation-error", "mm", mean(oursE, false), "PCL point-to-plane ICP", mean(icpE, false), notes)};
}

constexpr const char* kBenchNames = "sdf-bake, sdf-sample, sdf-tracker, hand-triangulation, mano-fit-keypoints, mano-fit-surface, mano-load, joint-refine, pv-refine, hand-landmarks, segmentation, import-bag, qa-scan";

struct BenchArgs {
  std::string only;
  bool json = false;
};

int runBench(const BenchArgs& a) {
  // A real scanned mesh shipped by Debian (the Stanford bunny, simplified to <= 10k vertices).
  synth::SynthObject bunny = synth::makeSynthObject("bunny", 0);
  io::TriangleMesh mesh = bunny.mesh;
  std::string meshName = "bunny";
  try {
    const auto dragon = synth::makeSynthObject("dragon", 0);  // libcgal-demo's 10k-vertex dragon
    mesh = dragon.mesh;
    meshName = "dragon";
  } catch (const std::exception&) {
  }
  synth::computeNormals(mesh);
  nlohmann::json out{{"benchmarks", nlohmann::json::array()}};
  // A group runs when its name and --only share a prefix either way ("mano" for
  // "mano-fit-keypoints"); the entries not named by --only are dropped afterwards.
  auto want = [&](const std::string& name) { return a.only.empty() || name.rfind(a.only, 0) == 0 || a.only.rfind(name, 0) == 0; };
  if (want("sdf-bake")) out["benchmarks"].push_back(benchSdfBake(mesh, meshName));
  const auto grid = sdf::bakeSdf(mesh, sdf::BakeOptions{});
  if (want("sdf-sample")) out["benchmarks"].push_back(benchSdfSample(grid));
  if (want("sdf-tracker"))
    for (auto& e : benchTracker(mesh, grid, meshName)) out["benchmarks"].push_back(e);
  if (want("hand-triangulation"))
    for (auto& e : benchTriangulation()) out["benchmarks"].push_back(e);
  if (want("mano"))
    for (auto& e : benchManoFit()) out["benchmarks"].push_back(e);
  if (want("joint-refine"))
    for (auto& e : benchJointRefine()) out["benchmarks"].push_back(e);
  if (want("pv-refine"))
    for (auto& e : benchPvRefine()) out["benchmarks"].push_back(e);
  if (want("hand-landmarks"))
    for (auto& e : benchLandmarks()) out["benchmarks"].push_back(e);
  if (want("segmentation"))
    for (auto& e : benchSegmentation()) out["benchmarks"].push_back(e);
  if (want("import-bag"))
    for (auto& e : benchImportBag()) out["benchmarks"].push_back(e);
  if (want("qa"))
    for (auto& e : benchQa()) out["benchmarks"].push_back(e);
  nlohmann::json named = nlohmann::json::array();
  for (const auto& b : out["benchmarks"])
    if (b["name"].get<std::string>().rfind(a.only, 0) == 0) named.push_back(b);
  out["benchmarks"] = named;
  if (out["benchmarks"].empty()) {
    std::cerr << "hocap bench: no benchmark named '" << a.only << "' (" << kBenchNames << ")\n";
    return 2;
  }
  if (a.json) {
    std::cout << out.dump(2) << "\n";
  } else {
    for (const auto& b : out["benchmarks"])
      std::cout << b["name"].get<std::string>() << ": " << b["ours"].get<double>() << " " << b["unit"].get<std::string>() << "  vs  "
                << b["baseline"]["name"].get<std::string>() << ": " << b["baseline"]["value"].get<double>() << "  (ratio "
                << b["ratio"].get<double>() << ")\n    " << b["notes"].get<std::string>() << "\n";
  }
  return 0;
}

}  // namespace

CommandRunner addBenchCommand(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  auto* cmd = app.add_subcommand("bench", "Time the heavy stages next to what a user would otherwise use");
  cmd->add_option("--only", a->only, std::string("run only benchmarks whose name starts with this (") + kBenchNames + ")");
  cmd->add_flag("--json", a->json, "print one JSON document on stdout");
  return [a] { return runBench(*a); };
}

}  // namespace hocap::cli
