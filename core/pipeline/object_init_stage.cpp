// Stage `object-init`: one initial pose per object and frame from the per-view estimates
// (detect::PoseEstimator: FoundationPose ob_in_cam files of a real run or of `hocap synth`, or
// a lab's pose worker), fused across views with
// the paper's RANSAC consensus (PoseFusion). Writes fd_poses_merged_raw.npy (num_objects,N,7)
// and ob_in_world/<frame>.txt (8 values, the last a valid flag) as the reference scripts do.
#include <cmath>

#include "detect/pose_estimator.h"
#include "io/annotation_files.h"
#include "io/format_error.h"
#include "io/npy.h"
#include "io/pose_text.h"
#include "objects/object_registry.h"
#include "objects/pose_fusion.h"
#include "io/mesh_io.h"
#include "objects/global_init.h"
#include "objects/sdf_tracker.h"
#include "pipeline/object_cloud.h"
#include "pipeline/result_arrays.h"
#include "pipeline/stages.h"
#include "pipeline/segmentation_source.h"
#include "sdf/sdf_bake.h"
#include "io/layout_paths.h"
#include "io/pose_tracks.h"

namespace hocap::pipeline {
namespace {

// Without per-view estimates: a global search on the object's fused masked cloud in the first
// frame that has enough of it, then each frame tracked from the one before.
void builtinInitialisation(const StageContext& ctx, int k, io::PoseTracks& merged, QualityTable& q, StageReport& report) {
  const auto& seq = *ctx.sequence;
  const auto& obj = seq.objects[static_cast<std::size_t>(k)];
  std::optional<sdf::SdfGrid> grid;
  try {
    grid = sdf::loadOrBakeSdf(io::loadMesh(obj.cleaned_mesh), sdf::BakeOptions{}, ctx.cache_dir / "sdf");
  } catch (const io::FormatError& e) {
    for (int f = ctx.frames.begin; f < ctx.frames.end; ++f) report.failures.push_back({f, obj.id, e.what()});
    return;
  }
  const auto masks = segmentationDir(ctx);
  report.inputs.push_back(masks);
  objects::TrackerParams params;
  params.prior_weight = 0;  // nothing to tie to: the previous frame is the only reference
  const objects::SdfTracker tracker(*grid, params);
  std::optional<Eigen::Isometry3d> previous;
  for (int f = ctx.frames.begin; f < ctx.frames.end; ++f) {
    if (ctx.cancelled()) return;
    const auto cloud = objectCloud(seq, readFrameImages(seq, masks, f, report.failures), k);
    std::optional<Eigen::Isometry3d> pose;
    double rms = 0;
    if (previous) {
      const auto r = tracker.track(cloud, *previous, previous);
      if (r.ok && r.inlier_fraction > 0.6) {
        pose = r.world_from_object;
        rms = r.rms_sdf_m;
      }
    }
    if (!pose) {  // first frame, or the track was lost: search again
      const auto g = objects::globalInitialise(cloud, *grid);
      if (g.ok) {
        pose = g.world_from_object;
        rms = g.rms_sdf_m;
      } else {
        report.failures.push_back({f, obj.id, "built-in initialisation: " + g.reason});
      }
    }
    if (pose) {
      merged.set(k, f, *pose);
      previous = pose;
      q.set(obj.id, "rms_sdf", f, rms * 1000);
    } else if (previous) {
      merged.set(k, f, *previous);
    }
    if (ctx.progress) ctx.progress(f - ctx.frames.begin + 1, ctx.frames.size(), "searching " + obj.id);
  }
}

class ObjectInitStage : public Stage {
 public:
  std::string name() const override { return stage::kObjectInit; }

  StageReport run(const StageContext& ctx) override {
    const auto& seq = *ctx.sequence;
    const int N = seq.numFrames(), K = static_cast<int>(seq.objects.size());
    const auto solver = ctx.processed() / folder();
    const auto mergedPath = solver / io::paths::kFdPosesMerged;
    objects::FusionParams params;
    // The reference's 2 degrees suit FoundationPose's refined poses; per-view estimates with
    // 3 degree noise (the simulated detector) need 5 degrees, or a fifth of frames fall back.
    params.rotation_threshold_deg = 5.0;
    StageReport report;
    report.parameters = {{"min_views", params.min_views},
                         {"rotation_threshold_deg", params.rotation_threshold_deg},
                         {"translation_threshold_m", params.translation_threshold_m},
                         {"noisy_fraction", params.noisy_fraction},
                         {"source", ctx.worker(detect::WorkerKind::PoseEstimator)
                                        ? "the pose_estimator worker"
                                        : "ob_in_cam where present, else the built-in global search"}};
    // Symmetric objects' views agree up to their symmetry (the registry's); a registry that
    // cannot be read leaves every pose literal and says so, it does not stop the run.
    std::vector<std::string> ids;
    for (const auto& obj : seq.objects) ids.push_back(obj.id);
    std::map<std::string, objects::Symmetry> symmetries;
    try {
      symmetries = objects::registeredSymmetries(ids, ctx.registry);
    } catch (const objects::RegistryError& e) {
      report.failures.push_back({-1, "", std::string("symmetries taken as none: ") + e.what()});
    }
    for (const auto& id : ids) report.parameters["symmetry"][id] = objects::describeSymmetry(symmetries[id]);
    // A range run changes only its frames: start from the existing file when there is one.
    // Unreadable: the range is computed, the rest stays unset.
    io::PoseTracks merged(K, N);
    keepEarlier(mergedPath, merged, report, [&](const std::filesystem::path& p) { return io::readPoseTracks(p, K, N); });
    std::unique_ptr<detect::WorkerPoseEstimator> worker;  // one process for all objects
    QualityTable q(name(), N);
    q.setUnit("valid_views", "count");
    q.setUnit("inliers", "count");
    q.setUnit("confidence", "ratio");
    q.setUnit("rms_sdf", "mm");
    for (int k = 0; k < K; ++k) {
      const auto& obj = seq.objects[static_cast<std::size_t>(k)];
      // The per-view estimates: a pose worker's (with --worker pose_estimator=...; its answers
      // replace earlier files), else FoundationPose's files, else the built-in search on the
      // fused cloud.
      const auto inCam = ctx.input(std::filesystem::path(io::paths::kFdPoseSolver) / obj.id / "ob_in_cam");
      const bool haveFiles = std::filesystem::is_directory(inCam);
      const auto* workerConfig = ctx.worker(detect::WorkerKind::PoseEstimator);
      std::unique_ptr<detect::PoseEstimator> estimator;
      if (workerConfig) {
        if (!worker) worker = std::make_unique<detect::WorkerPoseEstimator>(*workerConfig, solver / ".worker-scratch");
      } else if (haveFiles) {
        estimator = std::make_unique<detect::ObInCamImporter>(inCam);
        report.inputs.push_back(inCam);
      } else {
        builtinInitialisation(ctx, k, merged, q, report);
        continue;
      }
      detect::PoseEstimator& source = estimator ? *estimator : *worker;
      const auto masks = segmentationDir(ctx);
      if (!estimator) report.inputs.push_back(masks);
      std::optional<Eigen::Isometry3d> previous;
      if (ctx.frames.begin > 0) {
        previous = merged.get(k, ctx.frames.begin - 1);
      }
      for (int f = ctx.frames.begin; f < ctx.frames.end; ++f) {
        if (ctx.cancelled()) return report;
        std::vector<std::optional<Eigen::Isometry3d>> views;
        for (const auto& cam : seq.realsense) {
          if (!cam.world_from_cam) {
            views.emplace_back();
            continue;
          }
          detect::PoseQuery query{obj.id, cam.serial, f, seq.colorPath(cam.serial, f), seq.depthPath(cam.serial, f),
                                  masks / cam.serial / "mask" / ("mask_" + io::frameId(f) + ".png"), k + 1, cam.K, obj.cleaned_mesh};
          const auto e = source.estimate(query);
          if (!e.error.empty()) report.failures.push_back({f, obj.id, cam.serial + ": " + e.error});
          views.push_back(e.cam_from_object ? std::optional(*cam.world_from_cam * *e.cam_from_object) : std::nullopt);
          // The worker's answers are kept as FoundationPose's would be, a later run imports them;
          // a view without one gets all -1, so no older run's file stays to be mixed in.
          if (!estimator)
            report.outputs.add(solver / obj.id / "ob_in_cam" / cam.serial / (io::frameId(f) + ".txt"), io::formatPoseText(e.cam_from_object));
        }
        params.symmetry = symmetries[obj.id];
        const auto r = objects::fusePoses(views, previous, params);
        q.set(obj.id, "valid_views", f, r.valid_views);
        q.set(obj.id, "inliers", f, static_cast<double>(r.inliers.size()));
        q.set(obj.id, "confidence", f, r.confidence);
        std::optional<Eigen::Isometry3d> pose;
        if (r.status == objects::FusionStatus::Fused) pose = r.world_from_object;
        else if (r.status == objects::FusionStatus::KeptPrevious) pose = previous;
        if (r.status != objects::FusionStatus::Fused) report.failures.push_back({f, obj.id, r.reason});
        if (pose) {
          merged.set(k, f, *pose);
          previous = pose;
        } else {
          merged.unset(k, f);
        }
        report.outputs.add(solver / obj.id / "ob_in_world" / (io::frameId(f) + ".txt"),
                           io::formatPoseText(pose, r.status == objects::FusionStatus::Fused));
        if (ctx.progress) ctx.progress(k * ctx.frames.size() + f - ctx.frames.begin + 1, K * ctx.frames.size(), "fusing " + obj.id);
      }
      // Frames before the first fused pose take the first one found: later stages need a start.
      int firstValid = -1;
      for (int f = 0; f < N && firstValid < 0; ++f)
        if (merged.isSet(k, f)) firstValid = f;
      if (firstValid >= 0)
        for (int f = 0; f < N; ++f)
          if (!merged.isSet(k, f)) std::copy_n(merged.at(k, firstValid), 7, merged.at(k, f));  // as stored, bit for bit
    }
    if (worker) {
      std::error_code ec;
      std::filesystem::remove_all(solver / ".worker-scratch", ec);  // the masks sent to it
    }
    report.outputs.add(mergedPath, io::serializeNpy(io::NpyArray::from<float>({static_cast<std::size_t>(K), static_cast<std::size_t>(N), 7}, merged.values())));
    report.quality = std::move(q);
    return report;
  }
};

}  // namespace

std::unique_ptr<Stage> makeObjectInitStage() { return std::make_unique<ObjectInitStage>(); }

}  // namespace hocap::pipeline
