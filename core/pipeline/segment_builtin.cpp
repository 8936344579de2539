// `segment` without SAM2 masks (or with --redetect): the built-in PromptSegmenter. The prompts'
// clicks are carried from their view into every RealSense view at the prompt frame, then each
// view is segmented frame by frame on its own thread (a view's frames depend on each other,
// views do not).
#include <atomic>
#include <fstream>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "detect/prompt_segmenter.h"
#include "io/format_error.h"
#include "io/image_io.h"
#include "pipeline/segmentation_source.h"

namespace hocap::pipeline {
namespace fs = std::filesystem;

fs::path segmentationDir(const StageContext& ctx) {
  const auto sam2 = ctx.input("processed/segmentation/sam2");
  if (fs::is_directory(sam2)) return sam2;
  const auto studio = ctx.root / "processed/segmentation/studio";
  if (fs::is_directory(studio)) return studio;
  return ctx.input("processed/segmentation/studio");
}

namespace {

geometry::PinholeCamera pinhole(const io::Camera& c) { return {c.K, *c.world_from_cam, c.width, c.height}; }

struct ObjectPrompt {
  int object = 0;
  int view = 0;  // the clicked view
  int frame = 0;
  std::vector<Eigen::Vector2d> clicks;  // positive ones
};

std::vector<ObjectPrompt> readPrompts(const fs::path& file, const io::Sequence& seq) {
  std::ifstream in(file);
  if (!in) throw io::FormatError(file, "no prompts (click two points on each object in the GUI, or make a synthetic sequence with hocap synth)");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw io::FormatError(file, std::string("not JSON: ") + e.what());
  }
  std::vector<ObjectPrompt> out;
  if (!j.contains("objects") || !j["objects"].is_object()) throw io::FormatError(file, "needs \"objects\": {\"<id>\": [...]}");
  for (std::size_t k = 0; k < seq.objects.size(); ++k) {
    const auto& id = seq.objects[k].id;
    if (!j["objects"].contains(id)) continue;
    for (const auto& p : j["objects"][id]) {
      ObjectPrompt op;
      op.object = static_cast<int>(k);
      op.view = -1;
      for (std::size_t v = 0; v < seq.realsense.size(); ++v)
        if (seq.realsense[v].serial == p.value("serial", std::string())) op.view = static_cast<int>(v);
      if (op.view < 0) throw io::FormatError(file, id + ": serial " + p.value("serial", std::string()) + " is not a RealSense camera");
      op.frame = p.value("frame", 0);
      for (const auto& pt : p.at("points"))
        if (pt.size() >= 3 && pt[2].get<int>() == 1) op.clicks.emplace_back(pt[0].get<double>(), pt[1].get<double>());
      if (!op.clicks.empty()) out.push_back(op);
    }
  }
  if (out.empty()) throw io::FormatError(file, "no positive click on any object of the sequence");
  return out;
}

}  // namespace

StageReport runBuiltinSegmentation(const StageContext& ctx) {
  const auto& seq = *ctx.sequence;
  const fs::path promptsFile = ctx.input("processed/studio/prompts.json");
  const auto prompts = readPrompts(promptsFile, seq);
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
  // Segmentation starts at the earliest prompt and runs to the range's end; frames before the
  // range are computed (each frame needs the last) but only the range is written.
  int first = ctx.frames.begin;
  for (const auto& p : prompts) first = std::min(first, p.frame);
  const fs::path out = ctx.processed() / "segmentation/studio";
  QualityTable q("segment", seq.numFrames());
  q.setUnit("views", "count");
  q.setUnit("pixels", "px");
  std::vector<std::vector<int>> pixels(static_cast<std::size_t>(V), std::vector<int>(static_cast<std::size_t>(K * seq.numFrames()), 0));
  std::mutex mutex;
  std::atomic<int> nextView{0}, done{0};
  const int total = V * (ctx.frames.end - first);
  auto work = [&] {
    for (int v = nextView++; v < V; v = nextView++) {
      const auto& cam = seq.realsense[static_cast<std::size_t>(v)];
      if (!cam.world_from_cam) continue;
      detect::PromptSegmenter segmenter(pinhole(cam), K, params);
      bool started = false;
      for (int f = first; f < ctx.frames.end; ++f) {
        if (ctx.cancelled()) return;
        cv::Mat labels;
        try {
          const cv::Mat bgr = io::readColorImage(seq.colorPath(cam.serial, f));
          const cv::Mat depth = io::readDepthImage(seq.depthPath(cam.serial, f));
          if (!started) {
            std::vector<std::vector<Eigen::Vector2d>> seeds(static_cast<std::size_t>(K));
            for (const auto& p : prompts) {
              if (p.frame != f) continue;
              const auto& clicked = seq.realsense[static_cast<std::size_t>(p.view)];
              auto& s = seeds[static_cast<std::size_t>(p.object)];
              if (p.view == v) s.insert(s.end(), p.clicks.begin(), p.clicks.end());
              else {
                const cv::Mat clickedDepth = io::readDepthImage(seq.depthPath(clicked.serial, f));
                const auto carried = detect::carryClicks(p.clicks, clickedDepth, pinhole(clicked), depth, pinhole(cam));
                s.insert(s.end(), carried.begin(), carried.end());
              }
            }
            labels = segmenter.start(bgr, depth, seeds);
            started = true;
          } else {
            labels = segmenter.next(bgr, depth);
          }
        } catch (const io::FormatError& e) {
          std::lock_guard lock(mutex);
          report.failures.push_back({f, "", cam.serial + ": " + e.what()});
          continue;
        }
        if (f >= ctx.frames.begin) {
          std::vector<uchar> png;
          cv::imencode(".png", labels, png);
          std::vector<std::byte> bytes(png.size());
          std::memcpy(bytes.data(), png.data(), png.size());
          for (int k = 0; k < K; ++k) pixels[static_cast<std::size_t>(v)][static_cast<std::size_t>(k * seq.numFrames() + f)] = cv::countNonZero(labels == k + 1);
          std::lock_guard lock(mutex);
          report.outputs.add(out / cam.serial / "mask" / ("mask_" + io::frameId(f) + ".png"), std::move(bytes));
        }
        const int d = ++done;
        if (ctx.progress) {
          std::lock_guard lock(mutex);
          ctx.progress(d, total, "segmenting from the prompts");
        }
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, ctx.threads); ++t) pool.emplace_back(work);
  for (auto& t : pool) t.join();
  for (int f = ctx.frames.begin; f < ctx.frames.end; ++f)
    for (int k = 0; k < K; ++k) {
      int views = 0, px = 0;
      for (int v = 0; v < V; ++v) {
        const int n = pixels[static_cast<std::size_t>(v)][static_cast<std::size_t>(k * seq.numFrames() + f)];
        px += n, views += n > 0;
      }
      q.set(seq.objects[static_cast<std::size_t>(k)].id, "views", f, views);
      q.set(seq.objects[static_cast<std::size_t>(k)].id, "pixels", f, px);
    }
  report.quality = std::move(q);
  return report;
}

}  // namespace hocap::pipeline
