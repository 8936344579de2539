// Stage `hand-fit`: MANO fitted to every frame's hands in the paper's two passes (eq. 7 with
// the prior of eq. 4). (a) ManoFitter on the smoothed triangulated joints plus the 2D
// landmarks that agree with them, warm started from the previous frame, then each frame fitted
// again tied to the mean pose of a window of its neighbours: poses_m_kpt.npy, the "initial"
// hand poses. (b) the same with the hand's points, isolated from the fused cloud of
// everything no object mask claims by distance to the pass-(a) surface (the reference's
// 0.01 m), against the posed MANO surface: poses_m.npy and joints_3d.npy. The joints of
// pass (a) go to joints_3d_kpt.npy beside them, for the evaluation of the initial poses.
#include <algorithm>
#include <cmath>

#include "hands/mano_files.h"
#include "hands/mano_fitter.h"
#include "hands/pose_window.h"
#include "io/format_error.h"
#include "io/npy.h"
#include "pipeline/constraints.h"
#include "pipeline/hand_joints.h"
#include "pipeline/hand_landmarks.h"
#include "pipeline/object_cloud.h"
#include "pipeline/result_arrays.h"
#include "pipeline/param_fields.h"
#include "pipeline/stages.h"
#include "pipeline/segmentation_source.h"
#include "pipeline/stage_params.h"
#include "io/layout_paths.h"

namespace hocap::pipeline {
namespace {

constexpr double kHandPointRadius = 0.01;
// The window pass of (a) (`--hand-window N`, off by default): the tie to the neighbours' mean
// pose in FitParams::smoothness units (rad^2, and mm^2 for the translation, next to the mean
// squared joint error in mm^2): light, so that the joints still decide. Off by default because
// the joints it fits are already spline-smoothed over time; on the synthetic recordings, whose
// hands move fast, a window only lags (60 frames: MPJPE +0.03 mm at N=1; +0.7 and +1.6 mm at N=3 with a 0.1 tie).
constexpr double kWindowTie = 0.01;
// A held joint (constraints.json) against weight 1 of each triangulated one: in the weighted
// mean of 21 joints it then carries about half the joint term, enough to move the finger there
// while the other joints keep the hand where it is.

class HandFitStage : public Stage {
 public:
  std::string name() const override { return stage::kHandFit; }

  StageReport run(const StageContext& ctx) override {
    const auto& seq = *ctx.sequence;
    const int N = seq.numFrames();
    const auto jointsPath = ctx.input(kTriangulatedJointsFile);
    const auto joints = readTriangulatedJoints(jointsPath, N);
    StageReport report;
    report.inputs = {jointsPath};
    std::optional<HandLandmarks> marks;
    if (const auto mp = ctx.input(kHandmarksFile); std::filesystem::exists(mp)) {
      marks = readHandLandmarks(mp, seq);
      report.inputs.push_back(mp);
    }
    const auto masks = segmentationDir(ctx);
    report.inputs.push_back(masks);

    std::array<double, 10> betas{};
    if (seq.betas.size() == 10) std::copy(seq.betas.begin(), seq.betas.end(), betas.begin());
    else report.failures.push_back({-1, "", "no MANO shape for the subject (calibration/mano): the mean shape is used"});

    const auto outDir = ctx.processed() / folder();
    std::vector<float> kpt(static_cast<std::size_t>(2 * N * 51), -1.0f), full = kpt, fitted(static_cast<std::size_t>(2 * N * 21 * 3), -1.0f), fittedKpt = fitted;
    keepEarlier(outDir / io::paths::kPosesMKeypoints, {2, static_cast<std::size_t>(N), 51}, kpt, report);
    keepEarlier(outDir / io::paths::kPosesM, {2, static_cast<std::size_t>(N), 51}, full, report);
    keepEarlier(outDir / "joints_3d.npy", {2, static_cast<std::size_t>(N), 21, 3}, fitted, report);
    keepEarlier(outDir / "joints_3d_kpt.npy", {2, static_cast<std::size_t>(N), 21, 3}, fittedKpt, report);

    hands::FitParams params;
    HandFitStageParams stageParams;
    stageParams.window = ctx.hand_window;  // --hand-window is the same setting; an explicit hand-fit.window override wins
    nlohmann::json userParams = nlohmann::json::object();
    applyParams(ctx, name(), handFitFields(), params, userParams);
    applyParams(ctx, name(), handFitStageFields(), stageParams, userParams);
    const hands::PoseWindow window{stageParams.window, std::max(1.0, stageParams.window / 2.0)};
    const double heldWeight = stageParams.held_joint_weight;
    report.parameters = {{"reprojection", params.reprojection}, {"surface", params.surface},
                         {"hand_point_radius_m", kHandPointRadius}, {"hand_cloud_voxel_m", kHandCloudVoxel},
                         {"window_radius", window.radius}, {"window_sigma", window.sigma}, {"window_tie", kWindowTie}, {"betas", betas}};
    report.parameters.update(userParams);
    const auto constraintsPath = ctx.input(kConstraintsFile);
    const Constraints constraints = readConstraints(constraintsPath, N);
    if (std::filesystem::exists(constraintsPath)) report.inputs.push_back(constraintsPath);
    QualityTable q(name(), N);
    for (const auto& [metric, unit] : std::vector<std::pair<std::string, std::string>>{
             {"joint_error_kpt", "mm"}, {"joint_error", "mm"}, {"surface_rms", "mm"}, {"hand_points", "count"}})
      q.setUnit(metric, unit);

    std::array<std::optional<hands::ManoModel>, 2> models;
    for (int s = 0; s < 2; ++s) {
      if (!sideInSequence(seq, s)) continue;
      const auto side = s == 0 ? hands::HandSide::Right : hands::HandSide::Left;
      models[static_cast<std::size_t>(s)] = hands::loadManoModelFor(side, ctx.mano_dir, seq.dataset_root);
      report.inputs.push_back(hands::findManoModel(side, ctx.mano_dir, seq.dataset_root));
    }

    // Pass (a) over all frames first: the window pass needs each frame's neighbours on both sides.
    struct FrameFit {
      std::array<Eigen::Vector3d, 21> targets;
      std::array<double, 21> weights{};
      std::vector<hands::JointObservation2D> observations;
    };
    const int F = ctx.frames.size();
    std::array<std::vector<FrameFit>, 2> data;
    std::array<std::vector<std::optional<hands::Pose51>>, 2> passA;
    for (int s = 0; s < 2; ++s) {
      data[static_cast<std::size_t>(s)].resize(static_cast<std::size_t>(F));
      passA[static_cast<std::size_t>(s)].resize(static_cast<std::size_t>(F));
      if (!models[static_cast<std::size_t>(s)]) continue;
      const hands::ManoFitter fitter(*models[static_cast<std::size_t>(s)], params);
      std::optional<hands::Pose51> previous;
      for (int f = ctx.frames.begin; f < ctx.frames.end; ++f) {
        if (ctx.cancelled()) return report;
        auto& d = data[static_cast<std::size_t>(s)][static_cast<std::size_t>(f - ctx.frames.begin)];
        if (joints.targets(s, f, d.targets, d.weights) == 0) {
          report.failures.push_back({f, kHandSides[s], "no triangulated joints"});
          previous.reset();
          continue;
        }
        // A joint an annotator dragged replaces the triangulated one in every pass; set
        // before the landmarks are chosen, so the 2D detections that disagree with it drop out.
        for (const auto& h : constraints.heldJoints(kHandSides[s], f)) {
          d.targets[static_cast<std::size_t>(h.joint)] = h.world;
          d.weights[static_cast<std::size_t>(h.joint)] = heldWeight;
        }
        hands::Pose51 start = hands::Pose51::Zero();
        if (previous) start = *previous;
        else if (d.weights[0] > 0) start.tail<3>() = d.targets[0];  // the fitter moves it rigidly onto the palm
        d.observations = agreeingLandmarks(seq, marks, s, f, d.targets, d.weights);
        const auto a = fitter.fitKeypoints(d.targets, d.weights, start, betas, previous, d.observations);
        if (!a.ok) {
          report.failures.push_back({f, kHandSides[s], "keypoint fit: " + a.reason});
          previous.reset();
          continue;
        }
        passA[static_cast<std::size_t>(s)][static_cast<std::size_t>(f - ctx.frames.begin)] = a.pose51;
        previous = a.pose51;
        q.set(kHandSides[s], "joint_error_kpt", f, a.mean_joint_error_m * 1000);
        if (ctx.progress) ctx.progress(s * F + f - ctx.frames.begin + 1, 4 * F, "fitting MANO to the keypoints");
      }
      // The window pass: each frame fitted again, tied to the mean of its neighbours' poses.
      if (window.radius <= 0) continue;
      hands::FitParams windowed = params;
      windowed.smoothness = kWindowTie;
      const hands::ManoFitter tied(*models[static_cast<std::size_t>(s)], windowed);
      const auto anchors = hands::windowMeanPoses(passA[static_cast<std::size_t>(s)], window);
      for (int i = 0; i < F; ++i) {
        if (!anchors[static_cast<std::size_t>(i)]) continue;
        const auto& d = data[static_cast<std::size_t>(s)][static_cast<std::size_t>(i)];
        const auto& anchor = *anchors[static_cast<std::size_t>(i)];
        const auto a = tied.fitKeypoints(d.targets, d.weights, anchor, betas, anchor, d.observations);
        if (!a.ok) continue;  // the unsmoothed fit stands
        passA[static_cast<std::size_t>(s)][static_cast<std::size_t>(i)] = a.pose51;
        q.set(kHandSides[s], "joint_error_kpt", ctx.frames.begin + i, a.mean_joint_error_m * 1000);
      }
    }

    std::array<std::optional<hands::Pose51>, 2> previous;
    for (int f = ctx.frames.begin; f < ctx.frames.end; ++f) {
      if (ctx.cancelled()) return report;
      std::vector<Eigen::Vector3f> cloud;
      bool cloudRead = false;
      for (int s = 0; s < 2; ++s) {
        const auto& poseA = passA[static_cast<std::size_t>(s)][static_cast<std::size_t>(f - ctx.frames.begin)];
        if (!poseA) {
          previous[static_cast<std::size_t>(s)].reset();
          continue;
        }
        const auto& model = *models[static_cast<std::size_t>(s)];
        const auto& d = data[static_cast<std::size_t>(s)][static_cast<std::size_t>(f - ctx.frames.begin)];
        store(kpt, s, N, f, *poseA);
        const auto posed = hands::forward(model, *poseA, betas);
        if (!cloudRead) {
          // Only the points near the hands: both hands' pass-(a) surfaces, grown by the radius.
          std::optional<geometry::AlignedBox> near;
          for (int o = 0; o < 2; ++o)
            if (const auto& p = passA[static_cast<std::size_t>(o)][static_cast<std::size_t>(f - ctx.frames.begin)])
              growBox(near, hands::forward(*models[static_cast<std::size_t>(o)], *p, betas).vertices, kHandPointRadius);
          cloud = nonObjectCloud(seq, readFrameImages(seq, masks, f, report.failures), kHandCloudVoxel, near);
          cloudRead = true;
        }
        storeJoints(fittedKpt, s, N, f, posed);
        const auto points = hands::isolateHandPoints(cloud, posed, kHandPointRadius, &model.faces);
        const hands::ManoFitter fitter(model, params);
        auto b = fitter.fitWithSurface(d.targets, d.weights, points, *poseA, betas, previous[static_cast<std::size_t>(s)], d.observations);
        if (!b.ok) {
          report.failures.push_back({f, kHandSides[s], "surface fit: " + b.reason + " (the keypoint fit stands in)"});
          b = fitter.fitKeypoints(d.targets, d.weights, *poseA, betas, previous[static_cast<std::size_t>(s)], d.observations);
          if (!b.ok) continue;
        }
        store(full, s, N, f, b.pose51);
        storeJoints(fitted, s, N, f, hands::forward(model, b.pose51, betas));
        previous[static_cast<std::size_t>(s)] = b.pose51;
        q.set(kHandSides[s], "joint_error", f, b.mean_joint_error_m * 1000);
        q.set(kHandSides[s], "surface_rms", f, b.rms_surface_m * 1000);
        q.set(kHandSides[s], "hand_points", f, static_cast<double>(points.size()));
      }
      if (ctx.progress) ctx.progress(2 * F + 2 * (f - ctx.frames.begin + 1), 4 * F, "fitting MANO to the hand points");
    }
    report.outputs.add(outDir / io::paths::kPosesMKeypoints, io::serializeNpy(io::NpyArray::from<float>({2, static_cast<std::size_t>(N), 51}, kpt)));
    report.outputs.add(outDir / io::paths::kPosesM, io::serializeNpy(io::NpyArray::from<float>({2, static_cast<std::size_t>(N), 51}, full)));
    report.outputs.add(outDir / "joints_3d.npy", io::serializeNpy(io::NpyArray::from<float>({2, static_cast<std::size_t>(N), 21, 3}, fitted)));
    report.outputs.add(outDir / "joints_3d_kpt.npy", io::serializeNpy(io::NpyArray::from<float>({2, static_cast<std::size_t>(N), 21, 3}, fittedKpt)));
    report.quality = std::move(q);
    return report;
  }

 private:
  static void storeJoints(std::vector<float>& joints, int s, int N, int f, const hands::ManoOutput& posed) {
    for (int j = 0; j < 21; ++j)
      for (int k = 0; k < 3; ++k) joints[((static_cast<std::size_t>(s) * N + f) * 21 + j) * 3 + k] = static_cast<float>(posed.joints21(j, k));
  }

  static void store(std::vector<float>& poses, int s, int N, int f, const hands::Pose51& p) {
    for (int k = 0; k < 51; ++k) poses[(static_cast<std::size_t>(s) * N + f) * 51 + k] = static_cast<float>(p[k]);
  }

  // The 2D landmarks of this hand that reproject within 14 px of its triangulated joints: the
  // rest (swapped hands, outliers) would pull the fit.
  static std::vector<hands::JointObservation2D> agreeingLandmarks(const io::Sequence& seq, const std::optional<HandLandmarks>& marks, int s,
                                                                  int f, const std::array<Eigen::Vector3d, 21>& targets,
                                                                  const std::array<double, 21>& weights) {
    std::vector<hands::JointObservation2D> out;
    if (!marks) return out;
    for (int v = 0; v < static_cast<int>(seq.realsense.size()); ++v) {
      const auto& c = seq.realsense[static_cast<std::size_t>(v)];
      if (!marks->hasView(v) || !c.world_from_cam) continue;
      const geometry::PinholeCamera cam{c.K, *c.world_from_cam, c.width, c.height};
      for (int j = 0; j < 21; ++j) {
        const auto& p = marks->at(v, s, f, j);
        if (!p || weights[static_cast<std::size_t>(j)] <= 0) continue;
        const auto proj = cam.projectWorld(targets[static_cast<std::size_t>(j)]);
        if (proj && (proj->head<2>() - *p).norm() <= 14.0) out.push_back({cam, j, *p, 1.0});
      }
    }
    return out;
  }
};

}  // namespace

std::unique_ptr<Stage> makeHandFitStage() { return std::make_unique<HandFitStage>(); }

}  // namespace hocap::pipeline
