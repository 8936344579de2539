// Stage `hand-calibrate` (the supplementary's shape calibration): the subject's MANO betas
// fitted to the hand's triangulated joints and isolated points over frames spread across
// the sequence (calibrateShape), written to calibration/mano/subject_N.yaml, which every
// later hand-fit of the subject reads. Both hands share the betas (HO-Cap's format); the hand
// seen in more frames is used. Not part of `--stages all`: a subject is calibrated once.
#include <algorithm>
#include <iomanip>
#include <sstream>

#include "hands/mano_files.h"
#include "hands/mano_shape.h"
#include "io/format_error.h"
#include "pipeline/hand_joints.h"
#include "pipeline/object_cloud.h"
#include "pipeline/stages.h"
#include "pipeline/segmentation_source.h"

namespace hocap::pipeline {
namespace {

constexpr int kCalibrationFrames = 12;
constexpr int kMinJoints = 18;  // a frame whose hand is mostly triangulated

class HandCalibrateStage : public Stage {
 public:
  std::string name() const override { return stage::kHandCalibrate; }

  StageReport run(const StageContext& ctx) override {
    const auto& seq = *ctx.sequence;
    const int N = seq.numFrames();
    const auto jointsPath = ctx.input(kTriangulatedJointsFile);
    const auto joints = readTriangulatedJoints(jointsPath, N);

    // The side with more well-triangulated frames in the range, and those frames.
    std::array<std::vector<int>, 2> usable;
    for (int s = 0; s < 2; ++s)
      for (int f = ctx.frames.begin; f < ctx.frames.end; ++f) {
        int n = 0;
        for (int j = 0; j < 21; ++j) n += joints.present(s, f, j);
        if (n >= kMinJoints) usable[static_cast<std::size_t>(s)].push_back(f);
      }
    const int s = usable[1].size() > usable[0].size() ? 1 : 0;
    const auto& candidates = usable[static_cast<std::size_t>(s)];
    if (candidates.size() < 3) throw std::runtime_error("hand-calibrate: fewer than 3 frames with a mostly triangulated hand in frames " +
                                                        std::to_string(ctx.frames.begin) + ":" + std::to_string(ctx.frames.end));
    std::vector<int> chosen;  // spread evenly: different poses constrain the shape best
    const int count = std::min<int>(kCalibrationFrames, static_cast<int>(candidates.size()));
    for (int i = 0; i < count; ++i) chosen.push_back(candidates[static_cast<std::size_t>(i * (static_cast<int>(candidates.size()) - 1) / std::max(1, count - 1))]);

    const auto side = s == 0 ? hands::HandSide::Right : hands::HandSide::Left;
    const auto model = hands::loadManoModelFor(side, ctx.mano_dir, seq.dataset_root);
    StageReport report;
    report.inputs = {jointsPath, hands::findManoModel(side, ctx.mano_dir, seq.dataset_root)};
    const auto masks = segmentationDir(ctx);
    hands::ShapeParams params;
    // From triangulated joints (4-5 mm noise) and depth, only the leading betas (overall size,
    // finger proportions) are observable: a firmer prior than on clean points keeps the rest
    // near the mean. On synthetic data (synth_a, 12 frames) it gives 0.5 relative error of the
    // betas (the first within 0.1) where 1e-4 gives 5, over-fitting the noise.
    params.beta_prior = 1.0;
    const hands::ManoFitter fitter(model, params.fit);
    const std::array<double, 10> mean{};
    std::vector<hands::ShapeFrame> frames;
    for (int f : chosen) {
      if (ctx.cancelled()) return report;
      hands::ShapeFrame frame;
      joints.targets(s, f, frame.targets, frame.weights);
      hands::Pose51 start = hands::Pose51::Zero();
      if (frame.weights[0] > 0) start.tail<3>() = frame.targets[0];
      const auto a = fitter.fitKeypoints(frame.targets, frame.weights, start, mean);
      if (!a.ok) {
        report.failures.push_back({f, kHandSides[s], "keypoint fit: " + a.reason});
        continue;
      }
      frame.startPose = a.pose51;
      const auto cloud = nonObjectCloud(seq, readFrameImages(seq, masks, f, report.failures));
      frame.handPoints = hands::isolateHandPoints(cloud, hands::forward(model, a.pose51, mean), 0.01, &model.faces);
      frames.push_back(std::move(frame));
      if (ctx.progress) ctx.progress(static_cast<int>(frames.size()), count, "collecting hand points");
    }
    const auto calibration = hands::calibrateShape(model, frames, 3, params);
    if (!calibration.ok) throw std::runtime_error("hand-calibrate: " + calibration.reason);
    std::ostringstream yaml;
    yaml << "betas: [" << std::setprecision(17);
    for (int b = 0; b < 10; ++b) yaml << (b ? ", " : "") << calibration.betas[static_cast<std::size_t>(b)];
    yaml << "]\n";
    report.outputs.add(io::manoShapePath(seq), yaml.str());
    report.parameters = {{"side", kHandSides[s]}, {"frames", chosen}, {"beta_prior", params.beta_prior}, {"betas", calibration.betas}};
    QualityTable q(name(), N);
    q.setUnit("joint_error", "mm");
    q.setUnit("surface_rms", "mm");
    for (std::size_t i = 0; i < frames.size() && i < calibration.joint_error_m.size(); ++i) {
      q.set(kHandSides[s], "joint_error", chosen[i], calibration.joint_error_m[i] * 1000);
      if (i < calibration.surface_rms_m.size()) q.set(kHandSides[s], "surface_rms", chosen[i], calibration.surface_rms_m[i] * 1000);
    }
    report.quality = std::move(q);
    return report;
  }
};

}  // namespace

std::unique_ptr<Stage> makeHandCalibrateStage() { return std::make_unique<HandCalibrateStage>(); }

}  // namespace hocap::pipeline
