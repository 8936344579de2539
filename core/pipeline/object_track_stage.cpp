// Stage `object-track`: every frame's object poses refined by SdfTracker against the fused
// cloud of all RealSense views, segmented by the masks (SAM2 layout), tied to the motion of
// the frames before (the paper's eq. 3). Each frame is solved from several starts (the
// constant-velocity prediction, the previous result, object-init's pose; a global search when
// the residual jumps) and keeps the best fit; object-init's pose gates the solve (see
// SdfTracker). After the pass, isolated flips are re-solved from their neighbours. Writes
// processed/object_pose_solver/poses_o.npy (num_objects,N,7); quality.json says per frame
// which start won ("start", codes in run.json's start_codes) and whether a flip was refused.
#include <cmath>
#include <map>

#include "geometry/se3.h"
#include "io/annotation_files.h"
#include "io/format_error.h"
#include "io/mesh_io.h"
#include "io/npy.h"
#include "objects/object_registry.h"
#include "objects/sdf_tracker.h"
#include "objects/track_starts.h"
#include "pipeline/constraints.h"
#include "pipeline/object_cloud.h"
#include "pipeline/result_arrays.h"
#include "pipeline/stages.h"
#include "pipeline/segmentation_source.h"
#include "pipeline/param_fields.h"
#include "pipeline/stage_params.h"
#include "pipeline/visible_surface.h"
#include "sdf/sdf_bake.h"
#include "io/layout_paths.h"
#include "io/pose_tracks.h"

namespace hocap::pipeline {
namespace {

// A frame this far from both neighbours (which agree) and from its initial pose is a flip.
constexpr double kFlipDeg = 10.0, kFlipM = 0.02;
// The neighbours' solution is taken unless the flipped pose fits clearly better.
constexpr double kFlipScoreSlack = 1.2;
// A frame whose score is this many times the object's median fits poorly.
constexpr double kPoorFit = 4.0;
// ... and with fewer of its points than this within the last band, it is not annotated.
constexpr double kMinInliers = 0.6;
// ... or with more of its surface than this seen through by the cameras.
constexpr double kMaxSeenThrough = 0.1;

class ObjectTrackStage : public Stage {
 public:
  std::string name() const override { return stage::kObjectTrack; }

  StageReport run(const StageContext& ctx) override {
    const auto& seq = *ctx.sequence;
    const int N = seq.numFrames(), K = static_cast<int>(seq.objects.size());
    const auto initPath = ctx.input(io::paths::kFdMergedPoses);
    if (!std::filesystem::exists(initPath)) throw io::FormatError(initPath, "no initial poses: run the object-init stage first");
    const auto init = io::readPoseTracks(initPath, K, N);
    const auto outPath = ctx.processed() / folder() / io::paths::kPosesO;
    StageReport report;
    io::PoseTracks poses = init;
    // A range run keeps the other frames; unreadable, they hold the initial poses.
    keepEarlier(outPath, poses, report, [&](const std::filesystem::path& p) { return io::readPoseTracks(p, K, N); });
    const auto masks = segmentationDir(ctx);
    report.inputs = {initPath, masks};
    objects::TrackerParams params;
    report.parameters = nlohmann::json::object();
    applyParams(ctx, name(), objectTrackFields(), params, report.parameters);
    report.parameters.update({{"bands_m", params.bands_m}, {"prior_gate_m", params.prior_gate_m}, {"ambiguity", params.ambiguity},
                         {"voxel_m", kObjectTrackVoxel}, {"sdf_voxel_m", 0.002},
                         {"flip_deg", kFlipDeg}, {"flip_m", kFlipM},
                         {"start_codes", {"predicted", "previous", "object-init", "neighbours", "search"}}});
    const auto constraintsPath = ctx.input(kConstraintsFile);
    const Constraints constraints = readConstraints(constraintsPath, N);
    if (std::filesystem::exists(constraintsPath)) report.inputs.push_back(constraintsPath);
    // An annotator's fix of object k on frame f: held exactly, never re-optimised.
    auto held = [&](int k, int f) { return constraints.heldPose(seq.objects[static_cast<std::size_t>(k)].id, f); };
    // One baked grid per object mesh, cached across runs by the mesh's content.
    std::vector<std::optional<sdf::SdfGrid>> grids(static_cast<std::size_t>(K));
    std::vector<SurfaceSamples> surfaces(static_cast<std::size_t>(K));
    for (int k = 0; k < K; ++k) {
      const auto& obj = seq.objects[static_cast<std::size_t>(k)];
      report.inputs.push_back(obj.cleaned_mesh);
      try {
        const auto mesh = io::loadMesh(obj.cleaned_mesh);
        surfaces[static_cast<std::size_t>(k)] = surfaceSamples(mesh);
        grids[static_cast<std::size_t>(k)] = sdf::loadOrBakeSdf(mesh, sdf::BakeOptions{}, ctx.cache_dir / "sdf");
      } catch (const io::FormatError& e) {
        for (int f = ctx.frames.begin; f < ctx.frames.end; ++f) report.failures.push_back({f, obj.id, e.what()});
      }
    }
    // Flips are judged up to the object's symmetry (the registry's): a can turned about its
    // axis is the same can.
    std::map<std::string, objects::Symmetry> symmetries;
    {
      std::vector<std::string> ids;
      for (const auto& obj : seq.objects) ids.push_back(obj.id);
      try {
        symmetries = objects::registeredSymmetries(ids, ctx.registry);
      } catch (const objects::RegistryError& e) {
        report.failures.push_back({-1, "", std::string("symmetries taken as none: ") + e.what()});
      }
    }
    QualityTable q(name(), N);
    for (const auto& [metric, unit] : std::vector<std::pair<std::string, std::string>>{
             {"rms_sdf", "mm"}, {"inlier_fraction", "ratio"}, {"points", "count"}, {"rotation_change", "deg"}, {"translation_change", "mm"},
             {"start", "grade"}, {"flip_refused", "flag"}, {"seen_through", "ratio"}})
      q.setUnit(metric, unit);
    if (!constraints.objects.empty()) q.setUnit("held", "ratio");
    // Per object: the last two results (the previous pose and the prediction) and the last
    // frames' scores (a jump in the residual is a lost track).
    struct Recent {
      std::optional<Eigen::Isometry3d> previous, before_previous;
      std::vector<double> scores;
      std::size_t most_points = 0;  // the largest cloud of the object so far
      void push(const std::optional<Eigen::Isometry3d>& pose, std::optional<double> score) {
        before_previous = previous;
        previous = pose;
        if (!pose) before_previous.reset();
        if (score) {
          scores.push_back(*score);
          if (scores.size() > 15) scores.erase(scores.begin());
        }
      }
    };
    std::vector<Recent> recent(static_cast<std::size_t>(K));
    // A range run continues from the frames before it (a fix there, or the earlier result).
    for (int k = 0; k < K; ++k)
      for (int f = std::max(0, ctx.frames.begin - 2); f < ctx.frames.begin; ++f) {
        if (const auto h = held(k, f)) recent[static_cast<std::size_t>(k)].push(*h, std::nullopt);
        else recent[static_cast<std::size_t>(k)].push(poses.get(k, f), std::nullopt);
      }
    // Each frame's result, for the flip check after the pass.
    struct Solved {
      bool ok = false;
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      double score = 0;  // judged: the SDF score plus the seen-through share at its cap
      double inlier_fraction = 1;
      double seen_through = 0;
    };
    std::vector<std::vector<Solved>> solved(static_cast<std::size_t>(K), std::vector<Solved>(static_cast<std::size_t>(N)));
    // Object-init's pose, unless it only repeats the frame before's: it then kept an older pose
    // for want of views, and is no estimate of this frame (an object leaving the view).
    auto initialPose = [&](int k, int f) -> std::optional<Eigen::Isometry3d> {
      const float* p = init.at(k, f);
      if (!init.isSet(k, f) || (f > 0 && std::equal(p, p + 7, init.at(k, f - 1)))) return std::nullopt;
      return init.get(k, f);
    };
    const double cap2 = params.bands_m.back() * params.bands_m.back();
    auto record = [&](int k, int f, const objects::TrackResult& r, double seenThrough, objects::TrackStart start,
                      const std::optional<Eigen::Isometry3d>& initPose, bool flipRefused) {
      const auto& id = seq.objects[static_cast<std::size_t>(k)].id;
      poses.set(k, f, r.world_from_object);
      solved[static_cast<std::size_t>(k)][static_cast<std::size_t>(f)] = {true, r.world_from_object, r.score + seenThrough * cap2, r.inlier_fraction,
                                                                          seenThrough};
      q.set(id, "seen_through", f, seenThrough);
      q.set(id, "rms_sdf", f, r.rms_sdf_m * 1000);
      q.set(id, "inlier_fraction", f, r.inlier_fraction);
      q.set(id, "points", f, r.points);
      q.set(id, "start", f, static_cast<int>(start));
      q.set(id, "flip_refused", f, flipRefused ? 1 : 0);
      if (initPose) {
        q.set(id, "rotation_change", f, geometry::rotationAngle(initPose->linear(), r.world_from_object.linear()) * 180 / M_PI);
        q.set(id, "translation_change", f, (initPose->translation() - r.world_from_object.translation()).norm() * 1000);
      }
    };
    for (int f = ctx.frames.begin; f < ctx.frames.end; ++f) {
      if (ctx.cancelled()) return report;
      // Depth and masks of all views, read once per frame for every object.
      const FrameImages images = readFrameImages(seq, masks, f, report.failures);
      for (int k = 0; k < K; ++k) {
        const auto& obj = seq.objects[static_cast<std::size_t>(k)];
        auto& mine = recent[static_cast<std::size_t>(k)];
        if (const auto h = held(k, f)) {
          // The next frame's smoothness term and start then come from the fix.
          poses.set(k, f, *h);
          mine.push(*h, std::nullopt);
          q.set(obj.id, "held", f, 1);
          continue;
        }
        if (!grids[static_cast<std::size_t>(k)]) continue;
        const auto initPose = initialPose(k, f);
        const auto cloud = objectCloud(seq, images, k, kObjectTrackVoxel);
        const objects::SdfTracker tracker(*grids[static_cast<std::size_t>(k)], params);
        objects::FrameStarts starts;
        starts.initial = initPose;
        starts.previous = mine.previous;
        starts.before_previous = mine.before_previous;
        starts.recent_scores = mine.scores;
        mine.most_points = std::max(mine.most_points, cloud.size());
        starts.min_search_points = mine.most_points * 3 / 10;
        starts.seen_through = [&](const Eigen::Isometry3d& pose) { return seenThroughShare(seq, images, surfaces[static_cast<std::size_t>(k)], pose); };
        const auto t = objects::trackFromStarts(tracker, *grids[static_cast<std::size_t>(k)], cloud, starts);
        if (!t.result.ok) {
          // The initial pose stands in, marked as failed. Not when no view sees the object at
          // all: the depth says nothing, and object-init then only repeats an older pose (an
          // object carried out of view would be annotated where it was last seen).
          if (initPose && !cloud.empty()) {
            report.failures.push_back({f, obj.id, t.result.reason});
            poses.set(k, f, *initPose);
          } else {
            report.failures.push_back({f, obj.id, t.result.reason + ": no pose written (-1)"});
            poses.unset(k, f);
          }
          mine.push(initPose, std::nullopt);
          continue;
        }
        record(k, f, t.result, t.seen_through, t.start, initPose, false);
        mine.push(t.result.world_from_object, t.judged);
      }
      if (ctx.progress) ctx.progress(f - ctx.frames.begin + 1, ctx.frames.size(), "tracking");
    }
    // A second look, from the last frame back, so that a frame fixed here can fix the one
    // before it (an object coming back into view is first seen from one side):
    // - a flip: a frame far from both its neighbours, which agree with each other, and from its
    //   own initial pose is a wrong minimum, not motion; it is solved again from its neighbours'
    //   poses and refused when that fits (nearly) as well: the data did not ask for the jump;
    // - a poor fit: a frame fitting far worse than the object's usual, next to one that fits
    //   well, is solved again from that neighbour (and its motion) and takes what fits better.
    for (int k = 0; k < K; ++k) {
      const auto& obj = seq.objects[static_cast<std::size_t>(k)];
      const auto& row = solved[static_cast<std::size_t>(k)];
      const auto symmetry = symmetries.count(obj.id) ? symmetries.at(obj.id) : objects::Symmetry{};
      std::vector<double> scores;
      for (int f = ctx.frames.begin; f < ctx.frames.end; ++f)
        if (row[static_cast<std::size_t>(f)].ok) scores.push_back(row[static_cast<std::size_t>(f)].score);
      if (scores.empty()) continue;
      std::nth_element(scores.begin(), scores.begin() + static_cast<std::ptrdiff_t>(scores.size() / 2), scores.end());
      const double usual = scores[scores.size() / 2];
      auto at = [&](int f) -> const Solved* {
        return f >= ctx.frames.begin && f < ctx.frames.end && row[static_cast<std::size_t>(f)].ok ? &row[static_cast<std::size_t>(f)] : nullptr;
      };
      auto fitsWell = [&](const Solved* s) { return s && s->score <= kPoorFit * usual; };
      for (int f = ctx.frames.end - 1; f >= ctx.frames.begin; --f) {
        if (ctx.cancelled()) return report;
        const Solved* here = at(f);
        if (!here) continue;
        const Solved *before = at(f - 1), *after = at(f + 1);
        const auto initPose = initialPose(k, f);
        const bool flip = before && after && objects::poseGap(here->pose, before->pose, symmetry).beyond(kFlipDeg, kFlipM) &&
                          objects::poseGap(here->pose, after->pose, symmetry).beyond(kFlipDeg, kFlipM) &&
                          !objects::poseGap(before->pose, after->pose, symmetry).beyond(kFlipDeg, kFlipM) &&
                          (!initPose || objects::poseGap(here->pose, *initPose, symmetry).beyond(kFlipDeg, kFlipM));
        const bool poor = here->score > kPoorFit * usual && (fitsWell(before) || fitsWell(after));
        if (!flip && !poor) continue;
        std::vector<Eigen::Isometry3d> starts;
        if (before && after) starts.push_back(geometry::interpolate(before->pose, after->pose, 0.5));
        if (before) starts.push_back(before->pose);
        if (after) starts.push_back(after->pose);
        if (before && at(f - 2)) starts.push_back(objects::predictConstantVelocity(at(f - 2)->pose, before->pose));
        if (after && at(f + 2)) starts.push_back(objects::predictConstantVelocity(at(f + 2)->pose, after->pose));
        const Eigen::Isometry3d reference = starts.front();
        std::vector<FrameFailure> ignored;  // already reported by the pass
        const auto images = readFrameImages(seq, masks, f, ignored);
        const auto cloud = objectCloud(seq, images, k, kObjectTrackVoxel);
        const objects::SdfTracker tracker(*grids[static_cast<std::size_t>(k)], params);
        std::optional<objects::TrackResult> best;
        double bestSeen = 0, bestJudged = 0;
        for (const auto& start : starts) {
          const auto r = tracker.track(cloud, start, reference, initPose);
          if (!r.ok) continue;
          const double seen = seenThroughShare(seq, images, surfaces[static_cast<std::size_t>(k)], r.world_from_object);
          if (!best || r.score + seen * cap2 < bestJudged) best = r, bestSeen = seen, bestJudged = r.score + seen * cap2;
        }
        // Still a poor fit, most points off the surface, and where neither neighbour is: not a
        // pose anyone should trust (an object seen again from one side). Not annotated, and said
        // so. Next to its neighbours it stays: the pose held, only the mask took in too much.
        auto refuse = [&](const Solved& fit) {
          if (!poor || fit.score <= kPoorFit * usual || (fit.inlier_fraction >= kMinInliers && fit.seen_through <= kMaxSeenThrough)) return false;
          for (const Solved* n : {before, after})
            if (n && !objects::poseGap(fit.pose, n->pose, symmetry).beyond(kFlipDeg, kFlipM)) return false;
          poses.unset(k, f);
          solved[static_cast<std::size_t>(k)][static_cast<std::size_t>(f)].ok = false;
          report.failures.push_back({f, obj.id, "fits poorly (" + std::to_string(static_cast<int>(100 * fit.inlier_fraction)) +
                                                    "% of the points within the band, " + std::to_string(static_cast<int>(100 * fit.seen_through)) +
                                                    "% of its surface seen through, from every start): no pose written (-1)"});
          return true;
        };
        if (!best) {
          refuse(*here);
          continue;
        }
        const double gapDeg = objects::poseGap(here->pose, best->world_from_object, symmetry).deg;
        if (flip && bestJudged <= kFlipScoreSlack * here->score && !objects::poseGap(best->world_from_object, reference, symmetry).beyond(kFlipDeg, kFlipM)) {
          record(k, f, *best, bestSeen, objects::TrackStart::Neighbours, initPose, true);
          report.failures.push_back({f, obj.id, "flip refused: re-solved from the neighbouring frames (" + std::to_string(gapDeg) + " deg away)"});
        } else if (poor && bestJudged < here->score * (1 - 1e-6)) {
          if (refuse({true, best->world_from_object, bestJudged, best->inlier_fraction, bestSeen})) continue;
          record(k, f, *best, bestSeen, objects::TrackStart::Neighbours, initPose, gapDeg > kFlipDeg);
          if (gapDeg > kFlipDeg)
            report.failures.push_back({f, obj.id, "wrong minimum refused: re-solved from the neighbouring frames (" + std::to_string(gapDeg) + " deg away)"});
        } else {
          refuse(*here);
        }
      }
    }
    report.outputs.add(outPath, io::serializeNpy(io::NpyArray::from<float>({static_cast<std::size_t>(K), static_cast<std::size_t>(N), 7}, poses.values())));
    report.quality = std::move(q);
    return report;
  }
};

}  // namespace

std::unique_ptr<Stage> makeObjectTrackStage() { return std::make_unique<ObjectTrackStage>(); }

}  // namespace hocap::pipeline
