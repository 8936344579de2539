// `segment` without SAM2 masks (or with --redetect): the built-in PromptSegmenter. The prompts'
// clicks are carried from their view into every RealSense view at the prompt frame, then the
// views are segmented together frame by frame (detect::MultiViewSegmenter).
#include <algorithm>
#include <atomic>
#include <fstream>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "detect/multi_view_segmenter.h"
#include "concurrency/parallel_for.h"
#include "pipeline/stage_names.h"
#include "io/format_error.h"
#include "io/image_io.h"
#include "io/mesh_io.h"
#include "pipeline/prompt_set.h"
#include "pipeline/segmentation_source.h"
#include "io/layout_paths.h"

namespace hocap::pipeline {
namespace fs = std::filesystem;

fs::path segmentationDir(const StageContext& ctx) {
  const auto sam2 = ctx.input(io::paths::kSam2Masks);
  if (ctx.mask_source == "sam2") return sam2;
  const auto studio = ctx.root / io::paths::kStudioMasks;
  if (ctx.mask_source != "studio" && fs::is_directory(sam2)) return sam2;
  if (fs::is_directory(studio)) return studio;
  return ctx.input(io::paths::kStudioMasks);
}

geometry::PinholeCamera pinhole(const io::Camera& c) {
  if (!c.world_from_cam) throw std::invalid_argument("camera " + c.serial + " has no pose: its extrinsics are missing from the calibration");
  return {c.K, *c.world_from_cam, c.width, c.height};
}

std::vector<ObjectPrompt> objectPrompts(const io::Sequence& seq, const PromptSet& prompts, std::vector<std::string>* unknownViews) {
  std::vector<ObjectPrompt> out;
  for (std::size_t k = 0; k < seq.objects.size(); ++k)
    for (const auto& e : prompts.entries(seq.objects[k].id)) {
      ObjectPrompt p;
      p.object = static_cast<int>(k);
      p.frame = e.frame;
      p.view = -1;
      for (std::size_t v = 0; v < seq.realsense.size(); ++v)
        if (seq.realsense[v].serial == e.serial) p.view = static_cast<int>(v);
      if (p.view < 0 && unknownViews) unknownViews->push_back(seq.objects[k].id + ": serial " + e.serial + " is not a RealSense camera");
      for (const auto& pt : e.points)
        if (pt.positive) p.clicks.emplace_back(pt.u, pt.v);
      if (p.view >= 0 && !p.clicks.empty()) out.push_back(std::move(p));
    }
  return out;
}

// prompts.json through PromptSet, the GUI's document: one parser and one set of errors.
std::vector<ObjectPrompt> readPrompts(const fs::path& file, const io::Sequence& seq) {
  if (!fs::exists(file)) throw io::FormatError(file, "no prompts (click two points on each object in the GUI, or make a synthetic sequence with hocap synth)");
  std::vector<std::string> unknown;
  auto out = objectPrompts(seq, PromptSet::read(file, seq.numFrames()), &unknown);
  if (!unknown.empty()) throw io::FormatError(file, unknown.front());
  if (out.empty()) throw io::FormatError(file, "no positive click on any object of the sequence");
  return out;
}

std::vector<std::vector<FrameRange>> readAbsentRanges(const fs::path& file, const io::Sequence& seq) {
  std::vector<std::vector<FrameRange>> out(seq.objects.size());
  const auto set = PromptSet::read(file, seq.numFrames());
  for (std::size_t k = 0; k < seq.objects.size(); ++k) out[k] = set.absent(seq.objects[k].id);
  return out;
}

std::vector<double> objectRadii(const io::Sequence& seq) {
  std::vector<double> radii;
  for (const auto& obj : seq.objects) {
    const auto mesh = io::loadMesh(obj.cleaned_mesh);
    Eigen::Vector3f lo = mesh.vertices.front(), hi = lo;
    for (const auto& v : mesh.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
    double r = 0;
    for (const auto& v : mesh.vertices) r = std::max(r, static_cast<double>((v - 0.5f * (lo + hi)).norm()));
    radii.push_back(r);
  }
  return radii;
}

std::vector<std::vector<Eigen::Vector2d>> promptSeeds(const io::Sequence& seq, const std::vector<ObjectPrompt>& prompts, int v, int f,
                                                      const cv::Mat& depth, std::vector<std::string>* problems) {
  const auto& cam = seq.realsense[static_cast<std::size_t>(v)];
  std::vector<std::vector<Eigen::Vector2d>> seeds(seq.objects.size());
  for (const auto& p : prompts) {
    if (p.frame != f) continue;
    const auto& clicked = seq.realsense[static_cast<std::size_t>(p.view)];
    auto& s = seeds[static_cast<std::size_t>(p.object)];
    if (p.view == v) {
      s.insert(s.end(), p.clicks.begin(), p.clicks.end());
      continue;
    }
    if (!clicked.world_from_cam || !cam.world_from_cam) continue;  // no extrinsics: nothing to carry with
    try {
      const cv::Mat clickedDepth = io::readDepthImage(seq.depthPath(clicked.serial, f));
      const auto carried = detect::carryClicks(p.clicks, clickedDepth, pinhole(clicked), depth, pinhole(cam));
      s.insert(s.end(), carried.begin(), carried.end());
    } catch (const io::FormatError& e) {
      // The clicked view's depth is unreadable: this view goes without that prompt, not without its frame.
      if (problems) problems->push_back(std::string("prompts not carried from ") + clicked.serial + ": " + e.what());
    }
  }
  return seeds;
}

MaskCoverage::MaskCoverage(const io::Sequence& seq)
    : seq_(seq), K_(static_cast<int>(seq.objects.size())), pixels_(seq.realsense.size() * seq.objects.size() * static_cast<std::size_t>(seq.numFrames()), 0) {}

void MaskCoverage::count(int view, int frame, const cv::Mat& labels) {
  for (int k = 0; k < K_; ++k) pixels_[static_cast<std::size_t>((view * K_ + k) * seq_.numFrames() + frame)] = cv::countNonZero(labels == k + 1);
}

QualityTable MaskCoverage::table(FrameRange frames) const {
  QualityTable q(stage::kSegment, seq_.numFrames());
  q.setUnit("views", "count");
  q.setUnit("pixels", "px");
  for (int f = frames.begin; f < frames.end; ++f)
    for (int k = 0; k < K_; ++k) {
      int views = 0, px = 0;
      for (int v = 0; v < static_cast<int>(seq_.realsense.size()); ++v) {
        const int n = pixels_[static_cast<std::size_t>((v * K_ + k) * seq_.numFrames() + f)];
        px += n, views += n > 0;
      }
      q.set(seq_.objects[static_cast<std::size_t>(k)].id, "views", f, views);
      q.set(seq_.objects[static_cast<std::size_t>(k)].id, "pixels", f, px);
    }
  return q;
}

detect::MultiViewSegmenter::Frame readSegmenterFrame(const io::Sequence& seq, const std::vector<ObjectPrompt>& prompts, const std::vector<int>& used,
                                                     int f, int threads, std::vector<FrameFailure>& failures) {
  const int U = static_cast<int>(used.size());
  const int K = static_cast<int>(seq.objects.size());
  // The frame's images, decoded in parallel; an unreadable view is reported and sits this
  // frame out.
  detect::MultiViewSegmenter::Frame frame;
  frame.bgr.resize(static_cast<std::size_t>(U));
  frame.depth.resize(static_cast<std::size_t>(U));
  frame.seeds.resize(static_cast<std::size_t>(U));
  frame.clicked.resize(static_cast<std::size_t>(K));
  for (const auto& p : prompts)
    if (p.frame == f)
      if (const auto it = std::find(used.begin(), used.end(), p.view); it != used.end())
        frame.clicked[static_cast<std::size_t>(p.object)].push_back(static_cast<int>(it - used.begin()));
  std::mutex mutex;
  concurrency::parallelFor(U, threads, [&](int i) {
      {
        const auto u = static_cast<std::size_t>(i);
        const auto& cam = seq.realsense[static_cast<std::size_t>(used[u])];
        try {
          frame.bgr[u] = io::readColorImage(seq.colorPath(cam.serial, f));
          frame.depth[u] = io::readDepthImage(seq.depthPath(cam.serial, f));
          if (frame.bgr[u].size() != frame.depth[u].size() || frame.bgr[u].cols != cam.width || frame.bgr[u].rows != cam.height)
            throw io::FormatError(seq.colorPath(cam.serial, f), "colour and depth sizes differ from each other or from the camera's");
          std::vector<std::string> problems;
          frame.seeds[u] = promptSeeds(seq, prompts, used[u], f, frame.depth[u], &problems);
          std::lock_guard lock(mutex);
          for (const auto& pr : problems) failures.push_back({f, "", cam.serial + ": " + pr});
        } catch (const io::FormatError& e) {
          frame.bgr[u] = cv::Mat(), frame.depth[u] = cv::Mat();
          std::lock_guard lock(mutex);
          failures.push_back({f, "", cam.serial + ": " + e.what()});
        }
      }
    });
  return frame;
}

StageReport runBuiltinSegmentation(const StageContext& ctx) {
  const auto& seq = *ctx.sequence;
  const fs::path promptsFile = ctx.input(io::paths::kPromptsFile);
  const auto prompts = readPrompts(promptsFile, seq);
  const auto absent = readAbsentRanges(promptsFile, seq);
  if (ctx.worker(detect::WorkerKind::Segmenter)) return runWorkerSegmentation(ctx, prompts);
  const int K = static_cast<int>(seq.objects.size());
  const int V = static_cast<int>(seq.realsense.size());
  StageReport report;
  report.inputs.push_back(promptsFile);
  const detect::SegmenterParams params;
  report.parameters = {{"source", "studio"},
                       {"mode", "built-in"},
                       {"table_clearance_m", params.table_clearance_m},
                       {"depth_step_m", params.depth_step_m},
                       {"roi_margin_px", params.roi_margin_px},
                       {"min_object_likelihood_ratio", params.min_object_likelihood_ratio}};
  const auto radii = objectRadii(seq);
  report.parameters["radius_slack"] = params.radius_slack;
  report.parameters["motion_per_frame_m"] = params.motion_per_frame_m;
  // Segmentation starts at the earliest prompt (each frame needs the last; frames of the range
  // before it show no object yet and get empty masks).
  int first = prompts.front().frame;
  for (const auto& p : prompts) first = std::min(first, p.frame);
  const fs::path out = ctx.root / io::paths::kStudioMasks;
  MaskCoverage coverage(seq);
  // Views without extrinsics cannot carry or take prompts: left out.
  std::vector<int> used;
  std::vector<geometry::PinholeCamera> cameras;
  for (int v = 0; v < V; ++v)
    if (seq.realsense[static_cast<std::size_t>(v)].world_from_cam) used.push_back(v), cameras.push_back(pinhole(seq.realsense[static_cast<std::size_t>(v)]));
  const int U = static_cast<int>(used.size());
  detect::MultiViewSegmenter segmenter(cameras, K, params, radii);
  for (int f = ctx.frames.begin; f < std::min(first, ctx.frames.end); ++f)
    for (int v : used) {
      const auto& cam = seq.realsense[static_cast<std::size_t>(v)];
      report.outputs.add(out / cam.serial / "mask" / ("mask_" + io::frameId(f) + ".png"), io::encodePng(cv::Mat::zeros(cam.height, cam.width, CV_8U)));
    }
  const int total = U * std::max(0, ctx.frames.end - first);
  int done = 0;
  for (int f = first; f < ctx.frames.end; ++f) {
    if (ctx.cancelled()) break;
    const auto frame = readSegmenterFrame(seq, prompts, used, f, ctx.threads, report.failures);
    segmenter.step(frame, ctx.threads);
    for (int i = 0; i < U; ++i) {
      if (!segmenter.error(i).empty())
        report.failures.push_back({f, "", seq.realsense[static_cast<std::size_t>(used[static_cast<std::size_t>(i)])].serial + ": " + segmenter.error(i)});
      if (!segmenter.segmented(i)) continue;
      done += 1;
      if (f < ctx.frames.begin) continue;
      const int v = used[static_cast<std::size_t>(i)];
      cv::Mat labels = segmenter.labels(i);
      // Where the annotator said an object is absent, its mask is empty whatever was found.
      for (std::size_t k = 0; k < absent.size(); ++k)
        for (const auto& r : absent[k])
          if (r.contains(f)) {
            labels = labels.clone();
            labels.setTo(0, labels == static_cast<int>(k) + 1);
          }
      coverage.count(v, f, labels);
      report.outputs.add(out / seq.realsense[static_cast<std::size_t>(v)].serial / "mask" / ("mask_" + io::frameId(f) + ".png"), io::encodePng(labels));
    }
    if (ctx.progress) ctx.progress(done, total, "segmenting from the prompts");
  }
  report.quality = coverage.table(ctx.frames);
  return report;
}

}  // namespace hocap::pipeline
