// `hand-detect` live: MediaPipe Hands (detect::HandLandmarker) on every RealSense image, each
// view on its own thread with its own networks (a view's frames are independent; nets are not
// shared across threads). Writes processed/hand_detection/mp_handmarks_results.npz in HO-Cap's
// layout: one key per serial, (2, N, 21, 2) int64 pixels, row 0 right, -1 missing; a range run
// keeps the other frames of an existing file, and the old file goes to backup. With a
// hand_landmarker worker configured (`--worker hand_landmarker=COMMAND`) the worker answers
// instead, one process per thread; its failures are reported per frame and view.
#include <atomic>
#include <cmath>
#include <algorithm>
#include <mutex>
#include <optional>
#include <thread>

#include "detect/hand_landmarker.h"
#include "concurrency/parallel_for.h"
#include "pipeline/stage_names.h"
#include "io/format_error.h"
#include "io/image_io.h"
#include "io/npz.h"
#include "pipeline/hand_joints.h"
#include "pipeline/hand_landmarks.h"
#include "pipeline/stages.h"

namespace hocap::pipeline {
namespace fs = std::filesystem;

StageReport runLiveHandDetection(const StageContext& ctx) {
  const auto& seq = *ctx.sequence;
  const int N = seq.numFrames();
  const int V = static_cast<int>(seq.realsense.size());
  const fs::path file = ctx.root / kHandmarksFile;  // the name starts with processed/
  const auto* workerConfig = ctx.worker(detect::WorkerKind::HandLandmarker);
  StageReport report;
  const detect::HandLandmarkerOptions options;
  if (workerConfig) {
    report.parameters = {{"source", "worker"}, {"worker", detect::commandLine(*workerConfig)}};
  } else {
    const fs::path modelDir = detect::findMediapipeDir();  // fails the stage, naming where it looked
    report.inputs.push_back(modelDir);
    report.parameters = {{"source", "mediapipe"}, {"model_dir", modelDir.string()}, {"max_hands", options.maxHands},
                         {"min_palm_score", options.minPalmScore}, {"min_presence", options.minPresence}};
  }
  // Start from the existing file's values (a range run changes only its frames).
  const std::size_t perView = 2 * static_cast<std::size_t>(N) * 21 * 2;
  std::vector<std::vector<std::int64_t>> marks(static_cast<std::size_t>(V), std::vector<std::int64_t>(perView, -1));
  if (const fs::path old = ctx.input(kHandmarksFile); fs::exists(old)) {
    try {
      const auto previous = readHandLandmarks(old, seq);
      for (int v = 0; v < V; ++v)
        if (previous.hasView(v))
          for (int s = 0; s < 2; ++s)
            for (int f = 0; f < N && f < previous.frames; ++f)
              for (int j = 0; j < 21; ++j)
                if (const auto& p = previous.at(v, s, f, j))
                  for (int k = 0; k < 2; ++k)
                    marks[static_cast<std::size_t>(v)][(((static_cast<std::size_t>(s) * N + f) * 21 + j) * 2) + k] = std::llround((*p)[k]);
    } catch (const io::FormatError& e) {
      report.failures.push_back({-1, "", std::string("earlier detections unreadable, replaced: ") + e.what()});
    }
  }
  QualityTable q(stage::kHandDetect, N);
  q.setUnit("views", "count");
  q.setUnit("presence", "ratio");
  std::vector<std::array<std::vector<int>, 2>> seen(static_cast<std::size_t>(N));
  std::mutex mutex;
  std::atomic<int> done{0};
  const int total = V * ctx.frames.size();
  // The hands of one image, most certain first, from MediaPipe here or from the worker.
  struct Found {
    int side = 0;  // 0 right, 1 left
    float score = 0;
    std::array<cv::Point2f, 21> landmarks;
  };
  // One landmarker (or worker process) per thread, made on its first view and kept for the rest.
  struct Detector {
    std::optional<detect::HandLandmarker> landmarker;
    std::optional<detect::ExternalWorker> worker;
  };
  std::vector<Detector> detectors(static_cast<std::size_t>(concurrency::slotsFor(V, ctx.threads)));
  auto work = [&](int v, int slot) {
    auto& landmarker = detectors[static_cast<std::size_t>(slot)].landmarker;
    auto& worker = detectors[static_cast<std::size_t>(slot)].worker;
    if (workerConfig && !worker) worker.emplace(*workerConfig);
    else if (!workerConfig && !landmarker) landmarker.emplace(options);
    const auto findHands = [&](const fs::path& image, std::string& error) {
      std::vector<Found> found;
      if (landmarker) {
        for (const auto& h : landmarker->detect(io::readColorImage(image))) {
          Found x{h.handedness == "right" ? 0 : 1, h.presence, {}};
          for (int j = 0; j < 21; ++j) x.landmarks[static_cast<std::size_t>(j)] = {h.landmarks[static_cast<std::size_t>(j)].x, h.landmarks[static_cast<std::size_t>(j)].y};
          found.push_back(x);
        }
        return found;
      }
      const auto r = worker->request(detect::handLandmarksRequest(image));
      if (!r.ok) {
        error = r.error;
        return found;
      }
      for (const auto& h : detect::answerHands(r.answer)) {
        Found x{h.side == "right" ? 0 : 1, static_cast<float>(h.score), {}};
        for (int j = 0; j < 21; ++j)
          x.landmarks[static_cast<std::size_t>(j)] = {static_cast<float>(h.landmarks[static_cast<std::size_t>(j)].x()),
                                                      static_cast<float>(h.landmarks[static_cast<std::size_t>(j)].y())};
        found.push_back(x);
      }
      std::stable_sort(found.begin(), found.end(), [](const Found& a, const Found& b) { return a.score > b.score; });
      return found;
    };
    {
      const auto& cam = seq.realsense[static_cast<std::size_t>(v)];
      for (int f = ctx.frames.begin; f < ctx.frames.end; ++f) {
        if (ctx.cancelled()) return;
        auto* out = marks[static_cast<std::size_t>(v)].data();
        try {
          std::string error;
          const auto hands = findHands(seq.colorPath(cam.serial, f), error);
          if (!error.empty()) {  // the worker failed here: the earlier values stay
            const int d = ++done;
            std::lock_guard lock(mutex);
            report.failures.push_back({f, "", cam.serial + ": " + error});
            if (ctx.progress) ctx.progress(d, total, "detecting hands");
            continue;
          }
          for (int s = 0; s < 2; ++s)
            for (int j = 0; j < 42; ++j) out[((static_cast<std::size_t>(s) * N + f) * 21) * 2 + static_cast<std::size_t>(j)] = -1;
          // One hand per side: the most certain one.
          std::array<bool, 2> taken{false, false};
          for (const auto& h : hands) {
            const int s = h.side;
            if (taken[static_cast<std::size_t>(s)]) continue;
            taken[static_cast<std::size_t>(s)] = true;
            for (int j = 0; j < 21; ++j) {
              const auto& p = h.landmarks[static_cast<std::size_t>(j)];
              if (p.x < 0 || p.y < 0 || p.x >= static_cast<float>(cam.width) || p.y >= static_cast<float>(cam.height)) continue;  // -1 is missing: nothing outside
              const std::size_t at = ((static_cast<std::size_t>(s) * N + f) * 21 + j) * 2;
              out[at] = std::lround(p.x), out[at + 1] = std::lround(p.y);
            }
            std::lock_guard lock(mutex);
            seen[static_cast<std::size_t>(f)][static_cast<std::size_t>(s)].push_back(v);
            q.set(kHandSides[s], "presence", f, std::max(q.get(kHandSides[s], "presence", f).value_or(0.0), static_cast<double>(h.score)));
          }
        } catch (const std::exception& e) {
          std::lock_guard lock(mutex);
          report.failures.push_back({f, "", cam.serial + ": " + e.what()});
        }
        const int d = ++done;
        if (ctx.progress) {
          std::lock_guard lock(mutex);
          ctx.progress(d, total, "detecting hands (MediaPipe)");
        }
      }
    }
  };
  concurrency::parallelFor(V, ctx.threads, work);
  for (int f = ctx.frames.begin; f < ctx.frames.end; ++f)
    for (int s = 0; s < 2; ++s) q.set(kHandSides[s], "views", f, static_cast<double>(seen[static_cast<std::size_t>(f)][static_cast<std::size_t>(s)].size()));
  io::NpzArchive archive;
  for (int v = 0; v < V; ++v)
    archive.set(seq.realsense[static_cast<std::size_t>(v)].serial,
                io::NpyArray::from<std::int64_t>({2, static_cast<std::size_t>(N), 21, 2}, marks[static_cast<std::size_t>(v)]));
  report.outputs.add(file, io::serializeNpz(archive, io::NpzCompression::Deflated));
  report.quality = std::move(q);
  return report;
}

}  // namespace hocap::pipeline
