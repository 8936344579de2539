// Stage `hand-detect` as an import: MediaPipe's landmarks already in
// processed/hand_detection/mp_handmarks_results.npz (from `hocap synth` or the reference
// scripts) are checked and summarised per frame; nothing is rewritten. Without that file, or
// with --redetect, the live MediaPipe detector runs instead (hand_detect_live.cpp).
#include "io/format_error.h"
#include "pipeline/hand_joints.h"
#include "pipeline/hand_landmarks.h"
#include "pipeline/stages.h"

namespace hocap::pipeline {
namespace {

class HandDetectImportStage : public Stage {
 public:
  std::string name() const override { return stage::kHandDetect; }

  StageReport run(const StageContext& ctx) override {
    const auto& seq = *ctx.sequence;
    const auto path = ctx.input(kHandmarksFile);
    // A configured hand_landmarker worker is asked for: it runs even where a file exists.
    if (ctx.redetect || !std::filesystem::exists(path) || ctx.worker(detect::WorkerKind::HandLandmarker)) return runLiveHandDetection(ctx);
    const auto marks = readHandLandmarks(path, seq);
    StageReport report;
    report.inputs = {path};
    report.parameters = {{"source", "imported"}};
    for (const auto& p : marks.problems) report.failures.push_back({-1, "", p});
    QualityTable q(name(), seq.numFrames());
    q.setUnit("views", "count");
    q.setUnit("joints", "count");
    for (int f = ctx.frames.begin; f < ctx.frames.end; ++f) {
      for (int s = 0; s < 2; ++s) {
        int views = 0, joints = 0;
        for (int v = 0; v < static_cast<int>(seq.realsense.size()); ++v) {
          if (!marks.hasView(v)) continue;
          int here = 0;
          for (int j = 0; j < 21; ++j) here += marks.at(v, s, f, j).has_value();
          views += here > 0;
          joints += here;
        }
        q.set(kHandSides[s], "views", f, views);
        q.set(kHandSides[s], "joints", f, joints);
      }
    }
    report.quality = std::move(q);
    return report;
  }
};

}  // namespace

std::unique_ptr<Stage> makeHandDetectImportStage() { return std::make_unique<HandDetectImportStage>(); }

}  // namespace hocap::pipeline
