// Stage `hololens`: the HoloLens PV camera pose of every frame refined by PvPoseRefiner, which
// aligns the annotated scene (objects and hands at their refined poses, as the labels stage
// draws them) rendered into the PV view with the PV image's SAM2 object mask and edges,
// starting from the head tracker's holo_pv_poses_raw.npy and smoothed over time. Writes
// processed/holo_pose_solver/poses_pv.npy (N,7): xyzw quaternion + translation, PV camera to
// world.
#include <cmath>

#include "hololens/pv_pose_refiner.h"
#include "io/annotation_files.h"
#include "io/format_error.h"
#include "io/image_io.h"
#include "io/npy.h"
#include "pipeline/annotation_scene.h"
#include "pipeline/result_arrays.h"
#include "pipeline/stages.h"
#include "pipeline/segmentation_source.h"
#include "io/layout_paths.h"

namespace hocap::pipeline {
namespace {


class HololensStage : public Stage {
 public:
  std::string name() const override { return stage::kHololens; }

  StageReport run(const StageContext& ctx) override {
    const auto& seq = *ctx.sequence;
    const int N = seq.numFrames();
    if (!seq.hololens) {
      const auto meta = seq.folder / (seq.layout == io::Layout::V2 ? "meta.yaml" : "meta.json");
      throw io::FormatError(meta, "the sequence has no HoloLens camera (or its calibration failed): no PV poses to refine");
    }
    const auto& pv = *seq.hololens;
    const auto rawPath = ctx.input(io::paths::kPvRawPoses);
    if (!std::filesystem::exists(rawPath)) throw io::FormatError(rawPath, "no raw HoloLens PV poses: the recording's head-tracker poses are needed");
    const auto raw = io::readPosesPv(rawPath, N);

    StageReport report;
    report.inputs = {rawPath};
    const auto outPath = ctx.processed() / folder() / io::paths::kPosesPv;
    // A range run keeps the other frames of an earlier result; a first run starts them from raw.
    std::vector<Eigen::Isometry3d> poses = raw;
    keepEarlier(outPath, poses, report, [&](const std::filesystem::path& p) { return io::readPosesPv(p, N); });

    const AnnotationPoses scene = readAnnotationPoses(ctx);
    report.inputs.insert(report.inputs.end(), scene.sources.begin(), scene.sources.end());
    if (scene.sources.empty())
      report.failures.push_back({-1, "", "no object or hand poses (run object-track and hand-fit first): the smoothed raw poses are written"});
    const SceneMeshes meshes(seq, ctx.mano_dir);
    for (const auto& p : meshes.inputs()) report.inputs.push_back(p);

    const auto colorDir = seq.cameraDir(pv.serial);
    auto maskRoot = segmentationDir(ctx);
    if (!std::filesystem::is_directory(maskRoot / pv.serial)) {
      const auto studio = ctx.input(io::paths::kStudioMasks);
      if (std::filesystem::is_directory(studio / pv.serial)) maskRoot = studio;
    }
    const auto maskDir = maskRoot / pv.serial / "mask";
    report.inputs.push_back(colorDir);
    report.inputs.push_back(maskDir);
    const bool haveMasks = std::filesystem::is_directory(maskDir);
    if (!haveMasks) report.failures.push_back({-1, "", maskDir.string() + ": no SAM2 masks of the PV view: aligned to the image edges only"});

    const hololens::PvRefineParams params;
    report.parameters = {{"scale", params.scale},
                         {"rounds", params.rounds},
                         {"iterations", params.iterations},
                         {"mask_sigma_px", params.mask_sigma_px},
                         {"edge_sigma_px", params.edge_sigma_px},
                         {"huber_px", params.huber_px},
                         {"gate_px", params.gate_px},
                         {"prior_rot_deg", params.prior_rot_deg},
                         {"prior_trans_m", params.prior_trans_m},
                         {"smooth_radius", params.smooth_radius},
                         {"smooth_sigma", params.smooth_sigma},
                         {"final_smooth_radius", params.final_smooth_radius},
                         {"final_smooth_sigma", params.final_smooth_sigma},
                         {"canny", {params.canny_low, params.canny_high}},
                         {"mask_source", maskRoot.filename().string()}};

    const hololens::PvPoseRefiner refiner(geometry::PinholeCamera{pv.K, Eigen::Isometry3d::Identity(), pv.width, pv.height}, params);
    // Missing or unreadable files are per-frame evidence that is absent, never a stop.
    const hololens::EvidenceFn evidence = [&](int f) {
      hololens::PvEvidence ev;
      try {
        ev.color = io::readColorImage(seq.colorPath(pv.serial, f));
        if (ev.color.cols != pv.width || ev.color.rows != pv.height) ev.color.release();
      } catch (const std::exception&) {
      }
      if (!haveMasks) return ev;
      try {
        ev.mask = io::readMaskImage(maskDir / ("mask_" + io::frameId(f) + ".png"));
        if (ev.mask.cols != pv.width || ev.mask.rows != pv.height) ev.mask.release();
      } catch (const std::exception&) {
      }
      return ev;
    };
    const hololens::SceneDrawFn draw = [&](geometry::Rasterizer& r, int f) { meshes.draw(r, scene, f); };
    const auto progress = [&](int done, int total) {
      if (ctx.progress) ctx.progress(done, total, "aligning the PV view");
    };
    const auto results = refiner.refine(raw, ctx.frames.begin, ctx.frames.end, evidence, draw, ctx.threads, progress, ctx.cancel);
    if (ctx.cancelled()) return report;

    QualityTable q(name(), N);
    for (const auto& [metric, unit] : std::vector<std::pair<std::string, std::string>>{
             {"iou_before", "ratio"}, {"iou_after", "ratio"}, {"edge_px_before", "px"}, {"edge_px", "px"}, {"rotation_change", "deg"}, {"translation_change", "mm"}})
      q.setUnit(metric, unit);
    const std::string track = pv.serial;
    for (int i = 0; i < ctx.frames.size(); ++i) {
      const int f = ctx.frames.begin + i;
      const auto& r = results[static_cast<std::size_t>(i)];
      if (!r.refined) report.failures.push_back({f, track, r.reason + " (the smoothed raw pose stands in)"});
      if (hololens::validPose(r.world_from_cam)) poses[static_cast<std::size_t>(f)] = r.world_from_cam;
      const auto put = [&](const char* metric, double v) {
        if (std::isfinite(v)) q.set(track, metric, f, v);
      };
      put("iou_before", r.iou_before);
      put("iou_after", r.iou_after);
      put("edge_px_before", r.edge_px_before);
      put("edge_px", r.edge_px_after);
      const auto& before = raw[static_cast<std::size_t>(f)];
      if (hololens::validPose(before) && hololens::validPose(r.world_from_cam)) {
        put("rotation_change", Eigen::AngleAxisd(before.linear().transpose() * r.world_from_cam.linear()).angle() * 180 / M_PI);
        put("translation_change", (before.translation() - r.world_from_cam.translation()).norm() * 1000);
      }
    }
    std::vector<float> values(static_cast<std::size_t>(N) * 7, -1.0f);
    for (int f = 0; f < N; ++f)
      if (hololens::validPose(poses[static_cast<std::size_t>(f)])) io::poseToXyzwT(poses[static_cast<std::size_t>(f)], values.data() + static_cast<std::size_t>(f) * 7);
    report.outputs.add(outPath, io::serializeNpy(io::NpyArray::from<float>({static_cast<std::size_t>(N), 7}, values)));
    report.quality = std::move(q);
    return report;
  }
};

}  // namespace

std::unique_ptr<Stage> makeHololensStage() { return std::make_unique<HololensStage>(); }

}  // namespace hocap::pipeline
