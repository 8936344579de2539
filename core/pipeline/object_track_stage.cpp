// Stage `object-track`: every frame's object poses refined by SdfTracker against the fused
// cloud of all RealSense views, segmented by the masks (SAM2 layout), starting from
// object-init's poses and tied to the previous frame (the paper's eq. 3). Writes
// processed/object_pose_solver/poses_o.npy (num_objects,N,7).
#include <cmath>

#include "geometry/se3.h"
#include "io/annotation_files.h"
#include "io/format_error.h"
#include "io/mesh_io.h"
#include "io/npy.h"
#include "objects/sdf_tracker.h"
#include "pipeline/constraints.h"
#include "pipeline/object_cloud.h"
#include "pipeline/stages.h"
#include "pipeline/segmentation_source.h"
#include "pipeline/stage_params.h"
#include "sdf/sdf_bake.h"

namespace hocap::pipeline {
namespace {

class ObjectTrackStage : public Stage {
 public:
  std::string name() const override { return "object-track"; }
  std::string folder() const override { return "object_pose_solver"; }

  StageReport run(const StageContext& ctx) override {
    const auto& seq = *ctx.sequence;
    const int N = seq.numFrames(), K = static_cast<int>(seq.objects.size());
    const auto initPath = ctx.input("processed/fd_pose_solver/fd_poses_merged_raw.npy");
    if (!std::filesystem::exists(initPath)) throw io::FormatError(initPath, "no initial poses: run the object-init stage first");
    const auto init = io::readPosesO(initPath, K, N).values<float>();
    const auto outPath = ctx.processed() / folder() / "poses_o.npy";
    StageReport report;
    std::vector<float> poses = init;
    if (std::filesystem::exists(outPath)) {
      try {
        poses = io::readPosesO(outPath, K, N).values<float>();  // a range run keeps the other frames
      } catch (const io::FormatError& e) {
        // The earlier result cannot be kept (it goes to backup): say so, frames outside the
        // range then hold the initial poses.
        report.failures.push_back({-1, "", std::string("earlier result unreadable, replaced: ") + e.what()});
      }
    }
    const auto masks = segmentationDir(ctx);
    report.inputs = {initPath, masks};
    objects::TrackerParams params;
    params.smoothness = paramOr(ctx, name(), "smoothness", params.smoothness);
    params.huber_m = paramOr(ctx, name(), "huber_m", params.huber_m);
    params.iterations_per_band = paramOr(ctx, name(), "iterations_per_band", params.iterations_per_band);
    params.prior_weight = paramOr(ctx, name(), "prior_weight", params.prior_weight);
    report.parameters = {{"bands_m", params.bands_m}, {"iterations_per_band", params.iterations_per_band},
                         {"smoothness", params.smoothness}, {"huber_m", params.huber_m}, {"prior_weight", params.prior_weight},
                         {"voxel_m", kObjectCloudVoxel}, {"sdf_voxel_m", 0.002}};
    const auto constraintsPath = ctx.input(kConstraintsFile);
    const Constraints constraints = readConstraints(constraintsPath, N);
    if (std::filesystem::exists(constraintsPath)) report.inputs.push_back(constraintsPath);
    // An annotator's fix of object k on frame f: held exactly, never re-optimised.
    auto held = [&](int k, int f) { return constraints.heldPose(seq.objects[static_cast<std::size_t>(k)].id, f); };
    // One baked grid per object mesh, cached across runs by the mesh's content.
    std::vector<std::optional<sdf::SdfGrid>> grids(static_cast<std::size_t>(K));
    for (int k = 0; k < K; ++k) {
      const auto& obj = seq.objects[static_cast<std::size_t>(k)];
      report.inputs.push_back(obj.cleaned_mesh);
      try {
        grids[static_cast<std::size_t>(k)] = sdf::loadOrBakeSdf(io::loadMesh(obj.cleaned_mesh), sdf::BakeOptions{}, ctx.cache_dir / "sdf");
      } catch (const io::FormatError& e) {
        for (int f = ctx.frames.begin; f < ctx.frames.end; ++f) report.failures.push_back({f, obj.id, e.what()});
      }
    }
    QualityTable q(name(), N);
    for (const auto& [metric, unit] : std::vector<std::pair<std::string, std::string>>{
             {"rms_sdf", "mm"}, {"inlier_fraction", "ratio"}, {"points", "count"}, {"rotation_change", "deg"}, {"translation_change", "mm"}})
      q.setUnit(metric, unit);
    if (!constraints.objects.empty()) q.setUnit("held", "ratio");
    std::vector<std::optional<Eigen::Isometry3d>> previous(static_cast<std::size_t>(K));
    if (ctx.frames.begin > 0)
      for (int k = 0; k < K; ++k) {
        const float* p = poses.data() + (static_cast<std::size_t>(k) * N + ctx.frames.begin - 1) * 7;
        if (const auto h = held(k, ctx.frames.begin - 1)) previous[static_cast<std::size_t>(k)] = *h;
        else if (!io::isUnsetPose(p)) previous[static_cast<std::size_t>(k)] = io::poseFromXyzwT(p);
      }
    for (int f = ctx.frames.begin; f < ctx.frames.end; ++f) {
      if (ctx.cancelled()) return report;
      // Depth and masks of all views, read once per frame for every object.
      const FrameImages images = readFrameImages(seq, masks, f, report.failures);
      for (int k = 0; k < K; ++k) {
        const auto& obj = seq.objects[static_cast<std::size_t>(k)];
        if (const auto h = held(k, f)) {
          // The next frame's smoothness term and start then come from the fix.
          io::poseToXyzwT(*h, poses.data() + (static_cast<std::size_t>(k) * N + f) * 7);
          previous[static_cast<std::size_t>(k)] = *h;
          q.set(obj.id, "held", f, 1);
          continue;
        }
        if (!grids[static_cast<std::size_t>(k)]) continue;
        const float* start = init.data() + (static_cast<std::size_t>(k) * N + f) * 7;
        if (io::isUnsetPose(start)) {
          report.failures.push_back({f, obj.id, "no initial pose"});
          continue;
        }
        const auto cloud = objectCloud(seq, images, k);
        const Eigen::Isometry3d initPose = io::poseFromXyzwT(start);
        // Start from the initial pose (a few mm off, whatever the motion); when the previous
        // result also exists, start from it too and keep the better fit.
        const objects::SdfTracker tracker(*grids[static_cast<std::size_t>(k)], params);
        const auto& prev = previous[static_cast<std::size_t>(k)];
        auto r = tracker.track(cloud, initPose, prev, initPose);
        if (prev) {
          auto fromPrev = tracker.track(cloud, *prev, prev, initPose);
          auto score = [](const objects::TrackResult& t) { return t.ok ? t.rms_sdf_m / std::max(1e-3, t.inlier_fraction) : 1e9; };
          if (score(fromPrev) < score(r)) r = fromPrev;
        }
        float* out = poses.data() + (static_cast<std::size_t>(k) * N + f) * 7;
        if (!r.ok) {
          report.failures.push_back({f, obj.id, r.reason});
          std::copy(start, start + 7, out);  // the initial pose stands in, marked as failed
          previous[static_cast<std::size_t>(k)] = initPose;
          continue;
        }
        io::poseToXyzwT(r.world_from_object, out);
        previous[static_cast<std::size_t>(k)] = r.world_from_object;
        q.set(obj.id, "rms_sdf", f, r.rms_sdf_m * 1000);
        q.set(obj.id, "inlier_fraction", f, r.inlier_fraction);
        q.set(obj.id, "points", f, r.points);
        q.set(obj.id, "rotation_change", f, geometry::rotationAngle(initPose.linear(), r.world_from_object.linear()) * 180 / M_PI);
        q.set(obj.id, "translation_change", f, (initPose.translation() - r.world_from_object.translation()).norm() * 1000);
      }
      if (ctx.progress) ctx.progress(f - ctx.frames.begin + 1, ctx.frames.size(), "tracking");
    }
    report.outputs.add(outPath, io::serializeNpy(io::NpyArray::from<float>({static_cast<std::size_t>(K), static_cast<std::size_t>(N), 7}, poses)));
    report.quality = std::move(q);
    return report;
  }
};

}  // namespace

std::unique_ptr<Stage> makeObjectTrackStage() { return std::make_unique<ObjectTrackStage>(); }

}  // namespace hocap::pipeline
