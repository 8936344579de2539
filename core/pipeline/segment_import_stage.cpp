// Stage `segment`, importing: SAM2 masks made elsewhere (the reference scripts, or `hocap
// synth`) in processed/segmentation/sam2/<serial>/mask/mask_XXXXXX.png, value = object index + 1.
// It checks every mask and measures per object and frame how many views see it. Without SAM2
// masks, or with --redetect, the built-in segmenter runs from the prompts instead.
#include <opencv2/core.hpp>

#include "io/format_error.h"
#include "io/image_io.h"
#include "pipeline/segmentation_source.h"
#include "pipeline/stages.h"
#include "io/layout_paths.h"

namespace hocap::pipeline {
namespace {

class SegmentImportStage : public Stage {
 public:
  std::string name() const override { return stage::kSegment; }

  StageReport run(const StageContext& ctx) override {
    const auto& seq = *ctx.sequence;
    const auto sam2 = ctx.input(io::paths::kSam2Masks);
    // A configured segmenter worker is asked for: it runs even where sam2/ masks exist (the
    // old ones go to backup).
    if (!std::filesystem::is_directory(sam2) || ctx.redetect || ctx.worker(detect::WorkerKind::Segmenter)) return runBuiltinSegmentation(ctx);
    StageReport report;
    report.inputs.push_back(sam2);
    report.parameters = {{"source", "sam2"}, {"mode", "import"}};
    QualityTable q(name(), seq.numFrames());
    q.setUnit("views", "count");
    q.setUnit("pixels", "px");
    const int K = static_cast<int>(seq.objects.size());
    for (int f = ctx.frames.begin; f < ctx.frames.end; ++f) {
      if (ctx.cancelled()) break;
      std::vector<int> views(static_cast<std::size_t>(K), 0), pixels(static_cast<std::size_t>(K), 0);
      for (const auto& cam : seq.realsense) {
        const auto path = sam2 / cam.serial / "mask" / ("mask_" + io::frameId(f) + ".png");
        if (!std::filesystem::exists(path)) {
          report.failures.push_back({f, "", "mask missing: " + path.string()});
          continue;
        }
        try {
          const cv::Mat m = io::readMaskImage(path);
          if (m.cols != cam.width || m.rows != cam.height) {
            report.failures.push_back({f, "", path.string() + ": mask size differs from the camera's"});
            continue;
          }
          double maxValue = 0;
          cv::minMaxLoc(m, nullptr, &maxValue);
          if (maxValue > K) report.failures.push_back({f, "", path.string() + ": value " + std::to_string(int(maxValue)) + " names no object"});
          for (int k = 0; k < K; ++k) {
            const int n = cv::countNonZero(m == k + 1);
            pixels[static_cast<std::size_t>(k)] += n;
            views[static_cast<std::size_t>(k)] += n > 0;
          }
        } catch (const io::FormatError& e) {
          report.failures.push_back({f, "", e.what()});
        }
      }
      for (int k = 0; k < K; ++k) {
        q.set(seq.objects[static_cast<std::size_t>(k)].id, "views", f, views[static_cast<std::size_t>(k)]);
        q.set(seq.objects[static_cast<std::size_t>(k)].id, "pixels", f, pixels[static_cast<std::size_t>(k)]);
      }
      if (ctx.progress) ctx.progress(f - ctx.frames.begin + 1, ctx.frames.size(), "checking masks");
    }
    report.quality = std::move(q);
    return report;
  }
};

}  // namespace

std::unique_ptr<Stage> makeSegmentImportStage() { return std::make_unique<SegmentImportStage>(); }

}  // namespace hocap::pipeline
