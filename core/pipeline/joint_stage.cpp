// Stage `joint`: the paper's joint hand-object refinement, frame by frame in order (smoothness
// ties each frame's correction to the previous one's). Inputs: object-track's poses_o.npy and
// hand-fit's poses_m.npy; each object's segmented fused points and each hand's points isolated
// from the cloud no object mask claims, as the separate stages used. Writes
// joint_pose_solver/poses_o.npy, poses_m.npy and joints_3d.npy; per frame the deepest hand
// vertex inside an object before and after, and the residuals. An annotator's fixes
// (constraints.json) hold: a held object pose is the result on its frame and the hands fit
// around it; a held hand joint is a strong term (held_joint_weight per mm^2).
#include <algorithm>
#include <cmath>

#include "geometry/se3.h"
#include "io/annotation_files.h"
#include "io/format_error.h"
#include "io/npy.h"
#include "joint/joint_refiner.h"
#include "pipeline/annotation_scene.h"
#include "pipeline/constraints.h"
#include "pipeline/hand_joints.h"
#include "pipeline/object_cloud.h"
#include "pipeline/result_arrays.h"
#include "pipeline/stages.h"
#include "pipeline/segmentation_source.h"
#include "pipeline/param_fields.h"
#include "pipeline/stage_params.h"
#include "sdf/sdf_bake.h"
#include "io/layout_paths.h"
#include "io/pose_tracks.h"

namespace hocap::pipeline {
namespace {

constexpr double kHandPointRadius = 0.01;  // as hand-fit: the reference's 1 cm

class JointStage : public Stage {
 public:
  std::string name() const override { return stage::kJoint; }

  StageReport run(const StageContext& ctx) override {
    const auto& seq = *ctx.sequence;
    const int N = seq.numFrames();
    const auto K = static_cast<int>(seq.objects.size());
    const auto objectsIn = ctx.input(io::paths::kObjectTrackPoses);
    const auto handsIn = ctx.input(io::paths::kHandFitPoses);
    if (!std::filesystem::exists(objectsIn) && !std::filesystem::exists(handsIn))
      throw io::FormatError(objectsIn, "missing, and so is " + handsIn.string() + ": run object-track and hand-fit first");
    const AnnotationPoses input = readAnnotationPoses(ctx, PoseSource::Separate);
    const SceneMeshes scene(seq, ctx.mano_dir);
    StageReport report;
    report.inputs = input.sources;
    for (const auto& p : scene.inputs()) report.inputs.push_back(p);
    const auto masks = segmentationDir(ctx);
    report.inputs.push_back(masks);

    joint::JointParams params;
    nlohmann::json userParams = nlohmann::json::object();
    applyParams(ctx, name(), jointFields(), params, userParams);
    const joint::JointRefiner refiner(params);
    const auto constraintsPath = ctx.input(kConstraintsFile);
    const Constraints constraints = readConstraints(constraintsPath, N);
    if (std::filesystem::exists(constraintsPath)) report.inputs.push_back(constraintsPath);
    report.parameters = {{"object_sdf", params.object_sdf},         {"hand_surface", params.hand_surface},
                         {"pose_prior", params.pose_prior},         {"tie_rotation", params.tie_rotation},
                         {"tie_translation", params.tie_translation}, {"tie_pca", params.tie_pca},
                         {"penetration", params.penetration},       {"penetration_band_m", params.penetration_band_m},
                         {"max_hand_shift_m", params.max_hand_shift_m}, {"max_object_points", params.max_object_points}, {"max_object_sdf_increase_m", params.max_object_sdf_increase_m},
                         {"hand_point_radius_m", kHandPointRadius}, {"betas", input.betas}};
    report.parameters.update(userParams);  // the user-visible ones, as param_fields.h declares them

    std::vector<std::optional<sdf::SdfGrid>> grids(static_cast<std::size_t>(K));
    for (int k = 0; k < K; ++k) grids[static_cast<std::size_t>(k)] = sdf::loadOrBakeSdf(scene.object(k), sdf::BakeOptions{}, ctx.cache_dir / "sdf");

    // The outputs start as the inputs (a first range run still writes every frame), then take
    // an earlier joint result where there is one: a range run changes only its frames.
    const auto outDir = ctx.processed() / folder();
    const std::size_t n = static_cast<std::size_t>(N);
    io::PoseTracks posesO(K, N);
    std::vector<float> posesM(2 * n * 51, -1.0f), joints(2 * n * 21 * 3, -1.0f);
    for (int k = 0; k < K; ++k)
      for (int f = 0; f < N; ++f)
        if (const auto& p = input.objects[static_cast<std::size_t>(k)][static_cast<std::size_t>(f)]) posesO.set(k, f, *p);
    for (int s = 0; s < 2; ++s)
      for (int f = 0; f < N; ++f)
        if (const auto& p = input.hands[static_cast<std::size_t>(s)][static_cast<std::size_t>(f)]) storeHand(posesM, joints, scene, input.betas, s, N, f, *p);
    keepEarlier(outDir / io::paths::kPosesO, {static_cast<std::size_t>(K), n, 7}, posesO.values(), report);
    keepEarlier(outDir / io::paths::kPosesM, {2, n, 51}, posesM, report);
    keepEarlier(outDir / "joints_3d.npy", {2, n, 21, 3}, joints, report);

    QualityTable q(name(), N);
    for (const auto& [metric, unit] : std::vector<std::pair<std::string, std::string>>{{"penetration_before", "mm"},
                                                                                       {"penetration_after", "mm"},
                                                                                       {"surface_rms", "mm"},
                                                                                       {"rms_sdf", "mm"},
                                                                                       {"rotation_change", "deg"},
                                                                                       {"translation_change", "mm"}})
      q.setUnit(metric, unit);
    if (!constraints.objects.empty() || !constraints.hands.empty()) q.setUnit("held", "count");

    // The previous frame's refined poses: from the result being extended when a range starts later.
    std::vector<std::optional<Eigen::Isometry3d>> prevObject(static_cast<std::size_t>(K));
    std::array<std::optional<hands::Pose51>, 2> prevHand;
    if (ctx.frames.begin > 0) {
      const int f = ctx.frames.begin - 1;
      for (int k = 0; k < K; ++k)
        if (const auto p = posesO.get(k, f)) prevObject[static_cast<std::size_t>(k)] = *p;
      for (int s = 0; s < 2; ++s) prevHand[static_cast<std::size_t>(s)] = handAt(posesM, s, N, f);
    }

    for (int f = ctx.frames.begin; f < ctx.frames.end; ++f) {
      if (ctx.cancelled()) return report;
      const FrameImages images = readFrameImages(seq, masks, f, report.failures);
      std::vector<joint::ObjectInput> objects;
      std::vector<int> objectIndex;
      for (int k = 0; k < K; ++k) {
        const auto& id = seq.objects[static_cast<std::size_t>(k)].id;
        const auto heldPose = constraints.heldPose(id, f);
        // A held pose stands even where object-track has none, or ran before the fix.
        const auto& pose = heldPose ? heldPose : input.objects[static_cast<std::size_t>(k)][static_cast<std::size_t>(f)];
        if (!pose) {
          prevObject[static_cast<std::size_t>(k)].reset();
          continue;
        }
        objects.push_back({id, &*grids[static_cast<std::size_t>(k)], *pose,
                           smoothReference(prevObject[static_cast<std::size_t>(k)], f > 0 ? input.objects[static_cast<std::size_t>(k)][static_cast<std::size_t>(f - 1)] : std::nullopt, *pose),
                           objectCloud(seq, images, k, kObjectTrackVoxel), heldPose.has_value()});
        objectIndex.push_back(k);
        if (heldPose) q.set(id, "held", f, 1);
      }
      std::vector<joint::HandInput> handInputs;
      std::vector<hands::ManoOutput> posed;
      std::optional<geometry::AlignedBox> near;
      for (int s = 0; s < 2; ++s) {
        const auto& pose = input.hands[static_cast<std::size_t>(s)][static_cast<std::size_t>(f)];
        if (!pose || !scene.mano(s)) {
          prevHand[static_cast<std::size_t>(s)].reset();
          continue;
        }
        posed.push_back(hands::forward(*scene.mano(s), *pose, input.betas));
        growBox(near, posed.back().vertices, kHandPointRadius);
        handInputs.push_back({s, scene.mano(s), input.betas, *pose,
                              smoothReference(prevHand[static_cast<std::size_t>(s)], f > 0 ? input.hands[static_cast<std::size_t>(s)][static_cast<std::size_t>(f - 1)] : std::nullopt, *pose),
                              {}, {}});
        for (const auto& h : constraints.heldJoints(kHandSides[s], f)) handInputs.back().held_joints.emplace_back(h.joint, h.world);
        if (!handInputs.back().held_joints.empty()) q.set(kHandSides[s], "held", f, static_cast<double>(handInputs.back().held_joints.size()));
      }
      if (near) {
        const auto cloud = nonObjectCloud(seq, images, kHandCloudVoxel, near);
        for (std::size_t i = 0; i < handInputs.size(); ++i)
          handInputs[i].points = hands::isolateHandPoints(cloud, posed[i], kHandPointRadius, &scene.mano(handInputs[i].side)->faces);
      }
      if (objects.empty() && handInputs.empty()) {
        report.failures.push_back({f, "", "no object or hand pose in this frame"});
        continue;
      }
      const auto r = refiner.refine(objects, handInputs);
      if (!r.ok) {
        report.failures.push_back({f, "", r.reason + " (the inputs stand)"});
        for (std::size_t i = 0; i < objects.size(); ++i) prevObject[static_cast<std::size_t>(objectIndex[i])] = objects[i].world_from_object;
        for (const auto& h : handInputs) prevHand[static_cast<std::size_t>(h.side)] = h.pose;
        continue;
      }
      for (std::size_t i = 0; i < objects.size(); ++i) {
        const int k = objectIndex[i];
        const auto& id = seq.objects[static_cast<std::size_t>(k)].id;
        if (r.object_kept_input[i] && !objects[i].held)
          report.failures.push_back({f, id, "the joint solve fitted this object's points worse: object-track's pose kept"});
        // A held pose is written as given, not through the solver's quaternion and back.
        posesO.set(k, f, objects[i].held ? objects[i].world_from_object : r.objects[i]);
        prevObject[static_cast<std::size_t>(k)] = r.objects[i];
        q.set(id, "rms_sdf", f, r.object_rms_sdf_m[i] * 1000);
        q.set(id, "rotation_change", f, geometry::rotationAngle(objects[i].world_from_object.linear(), r.objects[i].linear()) * 180 / M_PI);
        q.set(id, "translation_change", f, (objects[i].world_from_object.translation() - r.objects[i].translation()).norm() * 1000);
      }
      for (std::size_t i = 0; i < handInputs.size(); ++i) {
        const int s = handInputs[i].side;
        if (r.hand_kept_input[i])
          report.failures.push_back({f, kHandSides[s], "the joint solve moved this hand more than 2 cm: hand-fit's pose kept"});
        storeHand(posesM, joints, scene, input.betas, s, N, f, r.hands[i]);
        prevHand[static_cast<std::size_t>(s)] = r.hands[i];
        q.set(kHandSides[s], "penetration_before", f, r.penetration_before_m[i] * 1000);
        q.set(kHandSides[s], "penetration_after", f, r.penetration_after_m[i] * 1000);
        q.set(kHandSides[s], "surface_rms", f, r.hand_rms_surface_m[i] * 1000);
      }
      if (ctx.progress) ctx.progress(f - ctx.frames.begin + 1, ctx.frames.size(), "refining hands and objects together");
    }
    report.outputs.add(outDir / io::paths::kPosesO, io::serializeNpy(io::NpyArray::from<float>({static_cast<std::size_t>(K), n, 7}, posesO.values())));
    report.outputs.add(outDir / io::paths::kPosesM, io::serializeNpy(io::NpyArray::from<float>({2, n, 51}, posesM)));
    report.outputs.add(outDir / "joints_3d.npy", io::serializeNpy(io::NpyArray::from<float>({2, n, 21, 3}, joints)));
    report.quality = std::move(q);
    return report;
  }

 private:
  // The smoothness term's reference: the previous frame's correction (refined against input)
  // carried onto this frame's input. Tying to the previous refined pose itself would pull every
  // moving hand and object back by its motion, the more the faster it moves; what should be
  // smooth is the correction.
  static std::optional<Eigen::Isometry3d> smoothReference(const std::optional<Eigen::Isometry3d>& refinedBefore,
                                                          const std::optional<Eigen::Isometry3d>& inputBefore, const Eigen::Isometry3d& input) {
    if (!refinedBefore) return std::nullopt;
    if (!inputBefore) return refinedBefore;
    return Eigen::Isometry3d(*refinedBefore * inputBefore->inverse() * input);
  }
  static std::optional<hands::Pose51> smoothReference(const std::optional<hands::Pose51>& refinedBefore,
                                                      const std::optional<hands::Pose51>& inputBefore, const hands::Pose51& input) {
    if (!refinedBefore) return std::nullopt;
    if (!inputBefore) return refinedBefore;
    return hands::Pose51(input + (*refinedBefore - *inputBefore));
  }

  static void storeHand(std::vector<float>& poses, std::vector<float>& joints, const SceneMeshes& scene, const std::array<double, 10>& betas, int s,
                        int N, int f, const hands::Pose51& pose) {
    const std::size_t row = static_cast<std::size_t>(s) * static_cast<std::size_t>(N) + static_cast<std::size_t>(f);
    for (int k = 0; k < 51; ++k) poses[row * 51 + k] = static_cast<float>(pose[k]);
    if (!scene.mano(s)) return;
    const auto out = hands::forward(*scene.mano(s), pose, betas);
    for (int j = 0; j < 21; ++j)
      for (int k = 0; k < 3; ++k) joints[(row * 21 + j) * 3 + k] = static_cast<float>(out.joints21(j, k));
  }

  static std::optional<hands::Pose51> handAt(const std::vector<float>& poses, int s, int N, int f) {
    const float* p = &poses[(static_cast<std::size_t>(s) * static_cast<std::size_t>(N) + static_cast<std::size_t>(f)) * 51];
    if (std::all_of(p, p + 51, [](float x) { return x == -1.0f; })) return std::nullopt;
    hands::Pose51 pose;
    for (int k = 0; k < 51; ++k) pose[k] = p[k];
    return pose;
  }
};

}  // namespace

std::unique_ptr<Stage> makeJointStage() { return std::make_unique<JointStage>(); }

}  // namespace hocap::pipeline
