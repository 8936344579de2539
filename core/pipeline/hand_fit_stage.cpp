// Stage `hand-fit`: MANO fitted to every frame's hands in the paper's two passes (eq. 7 with
// the prior of eq. 4). (a) ManoFitter on the smoothed triangulated joints plus the 2D
// landmarks that agree with them, warm started from the previous frame: poses_m_kpt.npy, the
// "initial" hand poses. (b) the same with the hand's points, isolated from the fused cloud of
// everything no object mask claims by distance to the pass-(a) surface (the reference's
// 0.01 m), against the posed MANO surface: poses_m.npy and joints_3d.npy. The joints of
// pass (a) go to joints_3d_kpt.npy beside them, for the evaluation of the initial poses.
#include <algorithm>
#include <cmath>

#include "hands/mano_files.h"
#include "hands/mano_fitter.h"
#include "io/format_error.h"
#include "io/npy.h"
#include "pipeline/hand_joints.h"
#include "pipeline/hand_landmarks.h"
#include "pipeline/object_cloud.h"
#include "pipeline/stages.h"

namespace hocap::pipeline {
namespace {

constexpr double kHandPointRadius = 0.01;

class HandFitStage : public Stage {
 public:
  std::string name() const override { return "hand-fit"; }
  std::string folder() const override { return "hand_pose_solver"; }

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
    const auto masks = ctx.input("processed/segmentation/sam2");
    report.inputs.push_back(masks);

    std::array<double, 10> betas{};
    if (seq.betas.size() == 10) std::copy(seq.betas.begin(), seq.betas.end(), betas.begin());
    else report.failures.push_back({-1, "", "no MANO shape for the subject (calibration/mano): the mean shape is used"});

    const auto outDir = ctx.processed() / folder();
    std::vector<float> kpt(static_cast<std::size_t>(2 * N * 51), -1.0f), full = kpt, fitted(static_cast<std::size_t>(2 * N * 21 * 3), -1.0f), fittedKpt = fitted;
    keepEarlier(outDir / "poses_m_kpt.npy", {2, static_cast<std::size_t>(N), 51}, kpt, report);
    keepEarlier(outDir / "poses_m.npy", {2, static_cast<std::size_t>(N), 51}, full, report);
    keepEarlier(outDir / "joints_3d.npy", {2, static_cast<std::size_t>(N), 21, 3}, fitted, report);
    keepEarlier(outDir / "joints_3d_kpt.npy", {2, static_cast<std::size_t>(N), 21, 3}, fittedKpt, report);

    const hands::FitParams params;
    report.parameters = {{"pose_prior", params.pose_prior}, {"smoothness", params.smoothness}, {"reprojection", params.reprojection},
                         {"surface", params.surface}, {"hand_point_radius_m", kHandPointRadius}, {"hand_cloud_voxel_m", kHandCloudVoxel},
                         {"betas", betas}};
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

    std::array<std::optional<hands::Pose51>, 2> previous;
    for (int f = ctx.frames.begin; f < ctx.frames.end; ++f) {
      if (ctx.cancelled()) return report;
      std::vector<Eigen::Vector3f> cloud;
      bool cloudRead = false;
      for (int s = 0; s < 2; ++s) {
        if (!models[static_cast<std::size_t>(s)]) continue;
        const hands::ManoFitter fitter(*models[static_cast<std::size_t>(s)], params);
        std::array<Eigen::Vector3d, 21> targets;
        std::array<double, 21> weights{};
        if (joints.targets(s, f, targets, weights) == 0) {
          report.failures.push_back({f, kHandSides[s], "no triangulated joints"});
          previous[static_cast<std::size_t>(s)].reset();
          continue;
        }
        hands::Pose51 start = hands::Pose51::Zero();
        if (previous[static_cast<std::size_t>(s)]) start = *previous[static_cast<std::size_t>(s)];
        else if (weights[0] > 0) start.tail<3>() = targets[0];  // the fitter moves it rigidly onto the palm
        const auto observations = agreeingLandmarks(seq, marks, s, f, targets, weights);
        const auto a = fitter.fitKeypoints(targets, weights, start, betas, previous[static_cast<std::size_t>(s)], observations);
        if (!a.ok) {
          report.failures.push_back({f, kHandSides[s], "keypoint fit: " + a.reason});
          previous[static_cast<std::size_t>(s)].reset();
          continue;
        }
        store(kpt, s, N, f, a.pose51);
        q.set(kHandSides[s], "joint_error_kpt", f, a.mean_joint_error_m * 1000);

        if (!cloudRead) {
          cloud = nonObjectCloud(seq, readFrameImages(seq, masks, f, report.failures));
          cloudRead = true;
        }
        const auto posed = hands::forward(*models[static_cast<std::size_t>(s)], a.pose51, betas);
        storeJoints(fittedKpt, s, N, f, posed);
        const auto points = hands::isolateHandPoints(cloud, posed, kHandPointRadius, &models[static_cast<std::size_t>(s)]->faces);
        auto b = fitter.fitWithSurface(targets, weights, points, a.pose51, betas, previous[static_cast<std::size_t>(s)], observations);
        if (!b.ok) {
          report.failures.push_back({f, kHandSides[s], "surface fit: " + b.reason + " (the keypoint fit stands in)"});
          b = a;
        }
        store(full, s, N, f, b.pose51);
        storeJoints(fitted, s, N, f, hands::forward(*models[static_cast<std::size_t>(s)], b.pose51, betas));
        previous[static_cast<std::size_t>(s)] = b.pose51;
        q.set(kHandSides[s], "joint_error", f, b.mean_joint_error_m * 1000);
        q.set(kHandSides[s], "surface_rms", f, b.rms_surface_m * 1000);
        q.set(kHandSides[s], "hand_points", f, static_cast<double>(points.size()));
      }
      if (ctx.progress) ctx.progress(f - ctx.frames.begin + 1, ctx.frames.size(), "fitting MANO");
    }
    report.outputs.add(outDir / "poses_m_kpt.npy", io::serializeNpy(io::NpyArray::from<float>({2, static_cast<std::size_t>(N), 51}, kpt)));
    report.outputs.add(outDir / "poses_m.npy", io::serializeNpy(io::NpyArray::from<float>({2, static_cast<std::size_t>(N), 51}, full)));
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

  // A range run keeps the other frames of an earlier result; an unreadable one is reported.
  static void keepEarlier(const std::filesystem::path& path, const std::vector<std::size_t>& shape, std::vector<float>& into, StageReport& report) {
    if (!std::filesystem::exists(path)) return;
    try {
      const auto a = io::readNpy(path);
      if (a.shape != shape) throw io::FormatError(path, "shape " + a.shapeString());
      into = a.values<float>();
    } catch (const std::exception& e) {
      report.failures.push_back({-1, "", std::string("earlier result unreadable, replaced: ") + e.what()});
    }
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
