// The hololens stage timed on a short synthetic recording written to a temporary folder: the
// scene at its true poses, the raw head-tracker PV poses (independent jitter per frame), the
// PV colour images and simulated SAM2 masks. PvPoseRefiner against the reference's selection:
// per frame, the raw poses of that frame and the 5 before it, each rendered into the PV view,
// the one whose objects overlap the mask best (IoU + Dice) kept. Both at the refiner's working
// resolution, one thread, evidence already in memory; errors against the true PV poses.
#include "bench_hololens.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>
#include <string>

#include "bench_entry.h"
#include "hololens/pv_pose_refiner.h"
#include "io/annotation_files.h"
#include "io/image_io.h"
#include "io/sequence.h"
#include "pipeline/run_request.h"
#include "pipeline/annotation_scene.h"
#include "synth/synth_world.h"
#include "io/layout_paths.h"

namespace hocap::cli {
namespace {

using Clock = std::chrono::steady_clock;
using Iso = Eigen::Isometry3d;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Enough frames for the refiner's temporal smoothing (8 each side) to matter, few enough that
// writing the recording (nine feeds) stays within seconds.
constexpr int kFrames = 20;
constexpr int kLookBack = 5;  // the reference's window
constexpr int kObjectLabels = 4;

// The refiner's matching camera, from the sequence's PV calibration.
geometry::PinholeCamera scaled(const io::Camera& pv, double s, const Iso& worldFromCam) {
  return geometry::scaledCamera(geometry::PinholeCamera{pv.K, Iso::Identity(), pv.width, pv.height}, s, worldFromCam);
}

// IoU + Dice of the objects rendered at the camera's pose against the mask, over all object
// labels together (hands drawn too: they hide objects in the mask as well).
double overlapScore(const geometry::PinholeCamera& cam, const cv::Mat& mask, const hololens::SceneDrawFn& draw, int frame) {
  geometry::Rasterizer r(cam);
  r.clear();
  draw(r, frame);
  long inter = 0, uni = 0, areas = 0;
  for (int k = 1; k <= kObjectLabels; ++k) {
    const cv::Mat a = r.labels() == k, b = mask == k;
    inter += cv::countNonZero(a & b);
    uni += cv::countNonZero(a | b);
    areas += cv::countNonZero(a) + cv::countNonZero(b);
  }
  if (uni == 0) return 0;
  return static_cast<double>(inter) / static_cast<double>(uni) + 2.0 * static_cast<double>(inter) / static_cast<double>(areas);
}

struct Errors {
  double deg, mm;
};

Errors medianErrors(const std::vector<Iso>& poses, const std::vector<Iso>& truth) {
  std::vector<double> rot, trans;
  for (std::size_t f = 0; f < poses.size(); ++f) {
    rot.push_back(Eigen::AngleAxisd(truth[f].linear().transpose() * poses[f].linear()).angle() * 180 / M_PI);
    trans.push_back((truth[f].translation() - poses[f].translation()).norm() * 1000);
  }
  const auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  return {median(rot), median(trans)};
}

}  // namespace

std::vector<nlohmann::json> benchPvRefine() {
  TempTree tmp{std::filesystem::temp_directory_path() / ("hocap-bench-pv-" + std::to_string(std::random_device{}()))};
  synth::SynthOptions options;
  options.out = tmp.path;
  options.frames = kFrames;
  options.seed = 3;
  auto t = Clock::now();
  const auto written = synth::generateSynthetic(options);
  const double synthS = since(t);
  const auto load = io::loadSequence(written.sequence);
  if (!load.sequence || !load.sequence->hololens) throw std::runtime_error("pv-refine bench: the synthetic recording has no HoloLens camera");
  const io::Sequence& seq = *load.sequence;
  const io::Camera& pv = *seq.hololens;
  const int N = seq.numFrames();

  // The scene at its true poses, put where object-track and hand-fit write theirs.
  for (const auto& [file, folder] : {std::pair{io::paths::kPosesO, io::paths::kObjectPoseSolverFolder}, std::pair{io::paths::kPosesM, io::paths::kHandPoseSolverFolder}}) {
    std::filesystem::create_directories(seq.folder / io::paths::kProcessed / folder);
    std::filesystem::copy_file(seq.folder / io::paths::kGroundTruth / file, seq.folder / io::paths::kProcessed / folder / file,
                               std::filesystem::copy_options::overwrite_existing);
  }
  const auto ctx = pipeline::makeContext(seq, pipeline::RunRequest{});
  const auto scene = pipeline::readAnnotationPoses(ctx, pipeline::PoseSource::Separate);
  const pipeline::SceneMeshes meshes(seq, {});
  const hololens::SceneDrawFn draw = [&](geometry::Rasterizer& r, int f) { meshes.draw(r, scene, f); };

  std::vector<hololens::PvEvidence> evidence(static_cast<std::size_t>(N));
  const auto maskDir = seq.folder / io::paths::kSam2Masks / pv.serial / "mask";
  for (int f = 0; f < N; ++f) {
    evidence[static_cast<std::size_t>(f)].color = io::readColorImage(seq.colorPath(pv.serial, f));
    evidence[static_cast<std::size_t>(f)].mask = io::readMaskImage(maskDir / ("mask_" + io::frameId(f) + ".png"));
  }
  const auto raw = io::readPosesPv(seq.folder / io::paths::kPvRawPoses, N);
  const auto truth = io::readPosesPv(seq.folder / io::paths::kTruthPosesPv, N);

  const hololens::PvRefineParams params;
  const hololens::PvPoseRefiner refiner(geometry::PinholeCamera{pv.K, Iso::Identity(), pv.width, pv.height}, params);
  t = Clock::now();
  const auto results = refiner.refine(raw, 0, N, [&](int f) { return evidence[static_cast<std::size_t>(f)]; }, draw, 1);
  const double oursS = since(t);
  std::vector<Iso> ours;
  int refined = 0;
  for (const auto& r : results) {
    ours.push_back(r.world_from_cam);
    refined += r.refined;
  }

  t = Clock::now();
  std::vector<Iso> picked(raw);
  const geometry::PinholeCamera work = scaled(pv, params.scale, Iso::Identity());
  for (int f = 0; f < N; ++f) {
    cv::Mat mask;
    cv::resize(evidence[static_cast<std::size_t>(f)].mask, mask, {work.width, work.height}, 0, 0, cv::INTER_NEAREST);
    double best = -1;
    for (int g = std::max(0, f - kLookBack); g <= f; ++g) {
      if (!hololens::validPose(raw[static_cast<std::size_t>(g)])) continue;
      const double score = overlapScore(scaled(pv, params.scale, raw[static_cast<std::size_t>(g)]), mask, draw, f);
      if (score > best) best = score, picked[static_cast<std::size_t>(f)] = raw[static_cast<std::size_t>(g)];
    }
  }
  const double baseS = since(t);

  const Errors rawE = medianErrors(raw, truth), oursE = medianErrors(ours, truth), baseE = medianErrors(picked, truth);
  const std::string notes = "synthetic recording of " + std::to_string(N) + " frames (written in " + fixed(synthS, 1) + " s, not in the figures), PV " +
                            std::to_string(pv.width) + "x" + std::to_string(pv.height) + ", scene at its true poses, both at " +
                            fixed(params.scale, 2) + "x resolution on one thread; median error vs true PV poses: raw " +
                            fixed(rawE.deg, 3) + " deg / " + fixed(rawE.mm, 2) + " mm, ours " + fixed(oursE.deg, 3) + " deg / " +
                            fixed(oursE.mm, 2) + " mm (" + std::to_string(refined) + "/" + std::to_string(N) + " frames refined), reference " +
                            fixed(baseE.deg, 3) + " deg / " + fixed(baseE.mm, 2) + " mm (raw poses only: no FoundationPose-tracked ones here)";
  return {benchEntry("pv-refine", "frames/s", N / oursS, "best of the last 5 raw poses by IoU+Dice (reference)", N / baseS, notes, false)};
}

}  // namespace hocap::cli
