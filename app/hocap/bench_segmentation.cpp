// The segment stage's built-in segmenter timed on a synthetic recording: per frame the 8
// RealSense views in parallel on 2 threads, then the cross-view re-acquisition, as
// runBuiltinSegmentation runs them. The baseline is what a user without SAM2 would reach for:
// cv::grabCut per object, view and frame, started from the last mask, on the same threads.
// Each frame's images are decoded before its clock starts, so both figures are the algorithms
// alone; grabCut starts from the built-in segmenter's first-frame masks, so the two differ only
// in how they carry a mask from frame to frame.
#include "concurrency/parallel_for.h"
#include "bench_segmentation.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <filesystem>
#include <functional>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>

#include "bench_entry.h"
#include "detect/multi_view_segmenter.h"
#include "io/image_io.h"
#include "io/sequence.h"
#include "pipeline/runner.h"
#include "pipeline/segmentation_source.h"
#include "synth/synth_world.h"
#include "io/layout_paths.h"

namespace hocap::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The demo's recording (60 frames, 2 objects, both hands, seed 1): the synthesiser fits its
// whole script (reach, pick up, hand over, put down) into the frames it is given.
constexpr int kFrames = 60;
constexpr std::uint64_t kSeed = 1;
constexpr int kThreads = 2;
// grabCut's start: the last mask probable object, a ring kRingPx wide around it probable
// background, beyond that background: of the settings tried on this recording, the best for
// grabCut within the entry's minute (mean IoU 0.53; a sure core of the mask eroded by 4 px
// 0.41, a 15 px ring about 0.4, a 45 px ring 0.52; 2 iterations 0.56 at 1.7 times the time).
// It works on the ring's box plus the segmenter's own ROI margin: both look at the same
// neighbourhood, and a whole 640x480 image per object would only make the baseline slower.
constexpr int kRingPx = 30, kGrabCutIterations = 1;

// Writing the recording takes about as long as the baseline runs, so it is made once and kept.
// It is written beside its final place and renamed, so an interrupted run leaves no half of it.
fs::path benchSequence(double& madeS, fs::path& root) {
  root = pipeline::defaultCacheDir() / "bench" / ("segmentation-" + std::to_string(kFrames) + "f-seed" + std::to_string(kSeed));
  const fs::path cached = root / "subject_1" / synth::sequenceNameForSeed(kSeed);
  madeS = 0;
  if (fs::exists(cached / io::paths::kTruthFile)) return cached;  // the synthesiser's last file
  std::error_code ec;
  fs::remove_all(root, ec);
  fs::create_directories(root.parent_path());
  const fs::path part = root.parent_path() / (root.filename().string() + ".part-" + std::to_string(std::random_device{}()));
  synth::SynthOptions options;
  options.out = part;
  options.frames = kFrames;
  options.seed = kSeed;
  options.threads = kThreads;
  const auto t = Clock::now();
  try {
    const auto written = synth::generateSynthetic(options);
    madeS = since(t);
    fs::rename(part, root);
    return root / fs::relative(written.sequence, part);
  } catch (...) {
    fs::remove_all(part, ec);
    throw;
  }
}

struct FrameImages {
  std::vector<cv::Mat> bgr, depth, truth;
};

FrameImages readFrame(const io::Sequence& seq, int f) {
  FrameImages in;
  for (const auto& cam : seq.realsense) {
    in.bgr.push_back(io::readColorImage(seq.colorPath(cam.serial, f)));
    in.depth.push_back(io::readDepthImage(seq.depthPath(cam.serial, f)));
    in.truth.push_back(io::readMaskImage(seq.folder / io::paths::kTruthMasks / cam.serial / ("mask_" + io::frameId(f) + ".png")));
  }
  return in;
}

// fn(v) for every view, on kThreads threads; the first exception is rethrown here.
void forViews(int V, const std::function<void(int)>& fn) { concurrency::parallelFor(V, kThreads, fn); }

// One view's next labels by grabCut from its last ones, object after object (where two claim
// a pixel the first keeps it). An object lost (fewer pixels than the segmenter's own bar) stays
// lost: grabCut has nothing to start from. `failures` counts grabCut calls that threw.
cv::Mat grabCutStep(const cv::Mat& bgr, const cv::Mat& last, int K, int& failures) {
  const detect::SegmenterParams params;
  const cv::Rect image(0, 0, last.cols, last.rows);
  const auto disc = [](int r) { return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1)); };
  cv::Mat out = cv::Mat::zeros(last.size(), CV_8U);
  for (int k = 0; k < K; ++k) {
    const cv::Mat prev = last == k + 1;
    if (cv::countNonZero(prev) < params.lost_below_px) continue;
    cv::Mat ring;
    cv::dilate(prev, ring, disc(kRingPx));
    cv::Mat mask(last.size(), CV_8U, cv::Scalar(cv::GC_BGD));
    mask.setTo(cv::GC_PR_BGD, ring);
    mask.setTo(cv::GC_PR_FGD, prev);
    const cv::Rect box = cv::boundingRect(ring);
    const int m = params.roi_margin_px;
    const cv::Rect roi = cv::Rect(box.x - m, box.y - m, box.width + 2 * m, box.height + 2 * m) & image;
    cv::Mat sub = mask(roi), bgdModel, fgdModel;
    // Its GMMs start from k-means on the thread's generator: seeded per call, the masks do not
    // depend on which thread took which view (unseeded, the mean IoU moved by 0.05 between runs).
    cv::theRNG() = cv::RNG(0x5eed);
    try {
      cv::grabCut(bgr(roi), sub, cv::Rect(), bgdModel, fgdModel, kGrabCutIterations, cv::GC_INIT_WITH_MASK);
    } catch (const cv::Exception&) {
      ++failures;
      continue;
    }
    out.setTo(k + 1, ((mask == cv::GC_FGD) | (mask == cv::GC_PR_FGD)) & (out == 0));
  }
  return out;
}

// IoU per object, view and frame where the labels or the truth show the object (as
// tests/acceptance/evaluate_segmentation.py counts); truth values above K are hands.
struct MeanIoU {
  double sum = 0;
  int n = 0;
  void add(const cv::Mat& labels, const cv::Mat& truth, int K) {
    for (int k = 1; k <= K; ++k) {
      const cv::Mat a = labels == k, b = truth == k;
      const int u = cv::countNonZero(a | b);
      if (u == 0) continue;
      sum += static_cast<double>(cv::countNonZero(a & b)) / u;
      ++n;
    }
  }
  double mean() const { return n ? sum / n : 0; }
};

}  // namespace

std::vector<nlohmann::json> benchSegmentation() {
  double madeS = 0;
  fs::path root;
  const fs::path folder = benchSequence(madeS, root);
  const auto load = io::loadSequence(folder);
  if (!load.sequence) throw std::runtime_error("segmentation bench: " + folder.string() + ": no sequence");
  const io::Sequence& seq = *load.sequence;
  const int V = static_cast<int>(seq.realsense.size()), K = static_cast<int>(seq.objects.size());
  const int N = std::min(seq.numFrames(), kFrames);
  if (V == 0 || K == 0 || N < 2) throw std::runtime_error("segmentation bench: " + folder.string() + ": needs views, objects and 2 frames");
  const auto prompts = pipeline::readPrompts(seq.folder / io::paths::kPromptsFile, seq);
  std::vector<geometry::PinholeCamera> cameras;
  for (const auto& cam : seq.realsense) {
    if (!cam.world_from_cam) throw std::runtime_error("segmentation bench: " + cam.serial + " has no extrinsics");
    cameras.push_back(pipeline::pinhole(cam));
  }
  // The stage's own multi-view segmenter, bounded by the meshes as the stage bounds it.
  detect::MultiViewSegmenter segmenter(cameras, K, detect::SegmenterParams{}, pipeline::objectRadii(seq));

  double oursS = 0, startS = 0, baseS = 0;
  std::vector<int> failures(static_cast<std::size_t>(V), 0);
  std::vector<cv::Mat> oursLabels(static_cast<std::size_t>(V)), baseLabels(static_cast<std::size_t>(V));
  MeanIoU oursIoU, baseIoU;
  for (int f = 0; f < N; ++f) {
    const FrameImages in = readFrame(seq, f);
    detect::MultiViewSegmenter::Frame frame{in.bgr, in.depth, {}, {}};
    if (f == 0) {  // the prompts, carried into every view before the clock starts
      for (int v = 0; v < V; ++v) frame.seeds.push_back(pipeline::promptSeeds(seq, prompts, v, 0, in.depth[static_cast<std::size_t>(v)]));
      frame.clicked.resize(static_cast<std::size_t>(K));
      for (const auto& p : prompts)
        if (p.frame == 0) frame.clicked[static_cast<std::size_t>(p.object)].push_back(p.view);
    }
    auto t = Clock::now();
    segmenter.step(frame, kThreads);
    const double s = since(t);
    oursS += s;
    if (f == 0) startS = s;
    for (int v = 0; v < V; ++v) oursLabels[static_cast<std::size_t>(v)] = segmenter.labels(v).clone();
    if (f == 0) {
      baseLabels = oursLabels;
      continue;
    }
    t = Clock::now();
    forViews(V, [&](int v) {
      baseLabels[static_cast<std::size_t>(v)] = grabCutStep(in.bgr[static_cast<std::size_t>(v)], baseLabels[static_cast<std::size_t>(v)], K,
                                                            failures[static_cast<std::size_t>(v)]);
    });
    baseS += since(t);
    for (int v = 0; v < V; ++v) {
      oursIoU.add(oursLabels[static_cast<std::size_t>(v)], in.truth[static_cast<std::size_t>(v)], K);
      baseIoU.add(baseLabels[static_cast<std::size_t>(v)], in.truth[static_cast<std::size_t>(v)], K);
    }
  }
  int failed = 0;
  for (int n : failures) failed += n;

  const std::string made = madeS > 0 ? "made in " + fixed(madeS, 1) + " s" : "cached";
  const std::string notes =
      "synthetic recording (seed " + std::to_string(kSeed) + ", " + std::to_string(N) + " frames, " + std::to_string(K) + " objects, both hands, " +
      std::to_string(V) + " views " + std::to_string(seq.realsense[0].width) + "x" + std::to_string(seq.realsense[0].height) + "; " + made +
      " in " + root.string() + ", not in the figures); images decoded before the clock, views in parallel on " + std::to_string(kThreads) +
      " threads for both; ours: start from the carried prompt clicks at frame 0 (" + fixed(startS, 2) +
      " s), then next per frame, with the stage's cross-view re-acquisition after each frame, over frames 0-" + std::to_string(N - 1) +
      "; grabCut (colour only): per object from its last mask (the mask probable object, a " + std::to_string(kRingPx) +
      " px ring around it probable background) on the ring's box + " + std::to_string(detect::SegmenterParams{}.roi_margin_px) +
      " px, " + std::to_string(kGrabCutIterations) + (kGrabCutIterations == 1 ? " iteration" : " iterations") + ", from ours' frame-0 masks, over frames 1-" + std::to_string(N - 1) +
      (failed ? " (" + std::to_string(failed) + " calls threw)" : "") + "; mean IoU vs ground truth over frames 1-" + std::to_string(N - 1) +
      " (per object, view and frame where either shows the object): ours " + fixed(oursIoU.mean(), 3) + " (" + std::to_string(oursIoU.n) + "), grabCut " +
      fixed(baseIoU.mean(), 3) + " (" + std::to_string(baseIoU.n) + ")";
  return {benchEntry("segmentation", "frames/s (8 views)", N / oursS,
                     "OpenCV grabCut per object and view from the last mask, " + std::to_string(kGrabCutIterations) + (kGrabCutIterations == 1 ? " iteration" : " iterations"),
                     (N - 1) / baseS, notes, false)};
}

}  // namespace hocap::cli
