// `segment` through a lab's segmenter worker (SAM2 or its own, `--worker segmenter=COMMAND`):
// per view, frame after frame, one request per object. On a prompt's frame the prompts are the
// clicks (carried into the other views with their depth); after it, two points deep inside the
// object's last mask in that view, followed into this frame by optical flow, so a per-image
// model propagates as the built-in one does (a video model can keep its own state: each
// request names the object, serial and frame).
// A view's frame whose request failed (crash, time-out, garbage) is reported and not written,
// so no half mask looks complete; the other frames and views carry on.
#include <atomic>
#include <mutex>
#include <optional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <thread>

#include "detect/external_worker.h"
#include "io/format_error.h"
#include "io/image_io.h"
#include "concurrency/parallel_for.h"
#include "pipeline/segmentation_source.h"
#include "io/layout_paths.h"

namespace hocap::pipeline {
namespace fs = std::filesystem;

namespace {

// The two points farthest from the mask's edge, apart from each other.
std::vector<detect::PointPrompt> insidePoints(const cv::Mat& mask) {
  std::vector<detect::PointPrompt> out;
  cv::Mat dist;
  cv::distanceTransform(mask, dist, cv::DIST_L2, 3);
  for (int i = 0; i < 2; ++i) {
    double best = 0;
    cv::Point at;
    cv::minMaxLoc(dist, nullptr, &best, nullptr, &at);
    if (best < 1) break;
    out.push_back({static_cast<double>(at.x), static_cast<double>(at.y), 1});
    cv::circle(dist, at, std::max(4, static_cast<int>(2 * best)), 0, -1);
  }
  return out;
}

// The points moved from the last frame into this one (pyramidal Lucas-Kanade); a point the flow
// loses stays where it was.
void followPoints(std::vector<detect::PointPrompt>& points, const cv::Mat& lastGray, const cv::Mat& gray) {
  if (points.empty() || lastGray.empty() || gray.empty() || lastGray.size() != gray.size()) return;
  std::vector<cv::Point2f> from, to;
  for (const auto& p : points) from.emplace_back(static_cast<float>(p.u), static_cast<float>(p.v));
  std::vector<uchar> status;
  std::vector<float> error;
  cv::calcOpticalFlowPyrLK(lastGray, gray, from, to, status, error, cv::Size(21, 21), 3);
  for (std::size_t i = 0; i < points.size(); ++i)
    if (status[i] && to[i].x >= 0 && to[i].y >= 0 && to[i].x < static_cast<float>(gray.cols) && to[i].y < static_cast<float>(gray.rows))
      points[i].u = to[i].x, points[i].v = to[i].y;
}

}  // namespace

StageReport runWorkerSegmentation(const StageContext& ctx, const std::vector<ObjectPrompt>& prompts) {
  const auto& seq = *ctx.sequence;
  const auto& config = *ctx.worker(detect::WorkerKind::Segmenter);
  const int K = static_cast<int>(seq.objects.size());
  const int V = static_cast<int>(seq.realsense.size());
  StageReport report;
  report.inputs.push_back(ctx.input(io::paths::kPromptsFile));
  report.parameters = {{"source", "sam2"}, {"mode", "worker"}, {"worker", detect::commandLine(config)},
                       {"request_timeout_s", static_cast<double>(config.request_timeout.count()) / 1000}};
  int first = ctx.frames.begin;
  for (const auto& p : prompts) first = std::min(first, p.frame);
  const fs::path out = ctx.root / io::paths::kSam2Masks;
  const fs::path scratch = ctx.processed() / io::paths::kSegmentationFolder / ".worker-scratch";
  MaskCoverage coverage(seq);
  std::mutex mutex;
  std::atomic<int> done{0};
  const int total = V * (ctx.frames.end - first);
  // One worker process per thread, started on its first view and kept for the rest.
  std::vector<std::optional<detect::ExternalWorker>> workers(static_cast<std::size_t>(concurrency::slotsFor(V, ctx.threads)));
  auto work = [&](int v, int slot) {
    auto& mine = workers[static_cast<std::size_t>(slot)];
    if (!mine) mine.emplace(config);
    auto& worker = *mine;
    {
      const auto& cam = seq.realsense[static_cast<std::size_t>(v)];
      // Each object's last mask here (0/255) and the image it was found in: after a failed
      // frame the points are followed from there.
      std::vector<cv::Mat> last(static_cast<std::size_t>(K)), lastGray(static_cast<std::size_t>(K));
      cv::Mat gray;
      for (int f = first; f < ctx.frames.end && !ctx.cancelled(); ++f) {
        const auto image = seq.colorPath(cam.serial, f), depthPath = seq.depthPath(cam.serial, f);
        std::vector<std::vector<Eigen::Vector2d>> seeds(static_cast<std::size_t>(K));
        try {
          std::vector<std::string> problems;
          seeds = promptSeeds(seq, prompts, v, f, io::readDepthImage(depthPath), &problems);
          gray = cv::Mat();  // a fresh buffer: the objects' last images keep theirs
          cv::cvtColor(io::readColorImage(image), gray, cv::COLOR_BGR2GRAY);
          std::lock_guard lock(mutex);
          for (const auto& pr : problems) report.failures.push_back({f, "", cam.serial + ": " + pr});
        } catch (const io::FormatError& e) {
          // This view's images are unreadable: nothing to ask about, nothing written.
          const int d = ++done;
          std::lock_guard lock(mutex);
          report.failures.push_back({f, "", cam.serial + ": " + e.what()});
          if (ctx.progress) ctx.progress(d, total, "segmenting with the worker");
          continue;
        }
        cv::Mat labels = cv::Mat::zeros(cam.height, cam.width, CV_8U);
        bool failed = false;
        for (int k = 0; k < K; ++k) {
          auto& prev = last[static_cast<std::size_t>(k)];
          std::vector<detect::PointPrompt> points;
          for (const auto& s : seeds[static_cast<std::size_t>(k)]) points.push_back({s.x(), s.y(), 1});
          if (points.empty() && !prev.empty()) {
            points = insidePoints(prev);
            followPoints(points, lastGray[static_cast<std::size_t>(k)], gray);
          }
          if (points.empty()) continue;  // not prompted here yet, or lost: nothing to ask
          const auto& id = seq.objects[static_cast<std::size_t>(k)].id;
          const fs::path maskFile = scratch / cam.serial / (id + "_" + io::frameId(f) + ".png");
          fs::create_directories(maskFile.parent_path());
          auto request = detect::segmentRequest(image, depthPath, points, maskFile);
          request["object_id"] = id;
          request["serial"] = cam.serial;
          request["frame"] = f;
          const auto r = worker.request(std::move(request));
          if (!r.ok) {
            failed = true;
            std::lock_guard lock(mutex);
            report.failures.push_back({f, id, cam.serial + ": " + r.error});
            continue;  // the next frame asks again from the last good mask
          }
          try {
            const cv::Mat m = io::readMaskImage(detect::answerMask(r.answer)) > 0;
            prev = cv::countNonZero(m) > 0 ? m : cv::Mat();
            lastGray[static_cast<std::size_t>(k)] = gray;
            if (!prev.empty()) labels.setTo(k + 1, m & (labels == 0));
          } catch (const io::FormatError& e) {
            failed = true;
            std::lock_guard lock(mutex);
            report.failures.push_back({f, id, cam.serial + ": " + e.what()});
          }
          std::error_code ec;
          fs::remove(maskFile, ec);  // ours; a worker that answered another path keeps its file
        }
        if (f >= ctx.frames.begin && !failed) {
          coverage.count(v, f, labels);
          std::lock_guard lock(mutex);
          report.outputs.add(out / cam.serial / "mask" / ("mask_" + io::frameId(f) + ".png"), io::encodePng(labels));
        }
        const int d = ++done;
        if (ctx.progress) {
          std::lock_guard lock(mutex);
          ctx.progress(d, total, "segmenting with the worker");
        }
      }
    }
  };
  concurrency::parallelFor(V, ctx.threads, work);
  std::string workerName;
  for (const auto& w : workers)
    if (w && workerName.empty() && !w->info().name.empty()) workerName = w->info().name + " " + w->info().version;
  std::error_code ec;
  fs::remove_all(scratch, ec);
  report.parameters["worker_name"] = workerName;
  report.quality = coverage.table(ctx.frames);
  return report;
}

}  // namespace hocap::pipeline
