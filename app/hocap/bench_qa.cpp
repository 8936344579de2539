// The quality scan timed on a released recording of 300 frames x 8 RealSense views, written
// to a temporary folder: the synthetic scene (two objects, both hands), its ground truth as the
// annotation, label files drawn by the labels stage. The scan runs on every core (a lone
// recording spreads its frames), with no cache (every file read and every view rendered).
// Against what any check of a recording costs at least, and what a reviewer's script does
// first: reading every depth image and label file once, on one thread as such a script does.
#include "bench_qa.h"

#include <chrono>
#include <filesystem>
#include <random>
#include <stdexcept>

#include "bench_entry.h"
#include "concurrency/parallel_for.h"
#include "io/annotation_files.h"
#include "io/image_io.h"
#include "io/layout_paths.h"
#include "io/sequence.h"
#include "pipeline/run_request.h"
#include "pipeline/runner.h"
#include "qa/dataset_scan.h"
#include "synth/synth_world.h"

namespace hocap::cli {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

constexpr int kFrames = 300;

}  // namespace

std::vector<nlohmann::json> benchQa() {
  namespace fs = std::filesystem;
  TempTree tmp{fs::temp_directory_path() / ("hocap-bench-qa-" + std::to_string(std::random_device{}()))};
  synth::SynthOptions options;
  options.out = tmp.path;
  options.frames = kFrames;
  options.seed = 21;
  options.threads = concurrency::threadsFor(0);
  auto t = Clock::now();
  const auto written = synth::generateSynthetic(options);
  const auto load = io::loadSequence(written.sequence);
  if (!load.sequence) throw std::runtime_error("qa bench: the synthetic recording cannot be read");
  const io::Sequence& seq = *load.sequence;
  // The ground truth as the joint stage's result, then the label files drawn from it.
  const fs::path joint = seq.folder / io::paths::kProcessed / io::paths::kJointPoseSolverFolder;
  fs::create_directories(joint);
  for (const char* file : {io::paths::kPosesO, io::paths::kPosesM})
    fs::copy_file(seq.folder / io::paths::kGroundTruth / file, joint / file, fs::copy_options::overwrite_existing);
  pipeline::RunRequest request;
  request.stages = "labels";
  const auto labels = pipeline::makeStage("labels");
  const auto run = pipeline::runStage(*labels, pipeline::makeContext(seq, request));
  if (!run.ok) throw std::runtime_error("qa bench: the labels stage failed: " + run.error);
  const double setupS = since(t);

  // The baseline: every depth image and label file read once, one thread.
  t = Clock::now();
  std::size_t pixels = 0;
  for (const auto& cam : seq.realsense)
    for (int f = 0; f < kFrames; ++f) {
      pixels += static_cast<std::size_t>(io::readDepthImage(seq.depthPath(cam.serial, f)).total());
      pixels += static_cast<std::size_t>(io::readLabelFrame(seq.labelPath(cam.serial, f), cam.height, cam.width).seg_mask.total());
    }
  const double readS = since(t);

  qa::ScanOptions scan;
  scan.reuse = false;
  scan.remember = false;
  t = Clock::now();
  const auto result = qa::scanRecordings({seq.folder}, scan);
  const double scanS = since(t);
  if (result.recordings.size() != 1) throw std::runtime_error("qa bench: the scan did not return the recording");
  const auto& r = result.recordings.front();
  const std::string notes = std::to_string(kFrames) + " frames x " + std::to_string(seq.realsense.size()) + " views, 2 objects, both hands, " +
                            std::to_string(concurrency::threadsFor(0)) + " threads for the scan; " + std::to_string(r.findings.size()) +
                            " findings on this clean recording; the baseline read " + std::to_string(pixels / 1000000) +
                            " Mpx of depth and masks on one thread; setup (synth + labels) " + fixed(setupS, 0) + " s";
  return {benchEntry("qa-scan", "s/recording", scanS, "reading each depth image and label file once", readS, notes)};
}

}  // namespace hocap::cli
