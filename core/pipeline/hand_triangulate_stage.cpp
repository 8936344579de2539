// Stage `hand-triangulate`: every joint of every hand and frame triangulated from the
// RealSense views' 2D landmarks by KeypointTriangulator, views whose hands were swapped
// taken back, then gaps filled and trajectories smoothed (hands/trajectory.h). Writes
// processed/hand_detection/mp_joints_3d_raw.npy and mp_joints_3d_interpolated.npy, (2,N,21,3)
// world metres, -1 where nothing is known.
#include <algorithm>
#include <cmath>

#include "hands/keypoint_triangulator.h"
#include "hands/trajectory.h"
#include "io/npy.h"
#include "pipeline/constraints.h"
#include "pipeline/hand_joints.h"
#include "pipeline/hand_landmarks.h"
#include "pipeline/result_arrays.h"
#include "pipeline/stage_params.h"
#include "pipeline/param_fields.h"
#include "pipeline/stages.h"

namespace hocap::pipeline {
namespace {

class HandTriangulateStage : public Stage {
 public:
  std::string name() const override { return stage::kHandTriangulate; }

  StageReport run(const StageContext& ctx) override {
    const auto& seq = *ctx.sequence;
    const int N = seq.numFrames();
    const auto path = ctx.input(kHandmarksFile);
    const auto marks = readHandLandmarks(path, seq);
    StageReport report;
    report.inputs = {path};
    for (const auto& p : marks.problems) report.failures.push_back({-1, "", p});

    std::vector<geometry::PinholeCamera> cameras;
    std::vector<int> viewOf;  // triangulator camera -> realsense index
    for (int v = 0; v < static_cast<int>(seq.realsense.size()); ++v) {
      const auto& c = seq.realsense[static_cast<std::size_t>(v)];
      if (!c.world_from_cam || !marks.hasView(v)) continue;
      cameras.push_back({c.K, *c.world_from_cam, c.width, c.height});
      viewOf.push_back(v);
    }
    const hands::KeypointTriangulator triangulator(cameras);
    hands::TrajectoryParams trajectory;
    nlohmann::json userParams = nlohmann::json::object();
    applyParams(ctx, name(), handTriangulateFields(), trajectory, userParams);
    const auto constraintsPath = ctx.input(kConstraintsFile);
    const Constraints constraints = readConstraints(constraintsPath, N);
    if (std::filesystem::exists(constraintsPath)) report.inputs.push_back(constraintsPath);
    const bool bothSides = sideInSequence(seq, 0) && sideInSequence(seq, 1);
    if (!constraints.swap_hands.empty() && !bothSides)
      report.failures.push_back({-1, "", "swap_hands in " + constraintsPath.string() + " left out: the sequence has one hand"});
    report.parameters = {{"inlier_px", triangulator.params().inlier_px}, {"min_views", triangulator.params().min_views},
                         {"max_gap", trajectory.max_gap}, {"bone_lengths", trajectory.bone_lengths}};
    report.parameters.update(userParams);

    QualityTable q(name(), N);
    for (const auto& [metric, unit] : std::vector<std::pair<std::string, std::string>>{
             {"joints", "count"}, {"views", "count"}, {"reprojection", "px"}, {"confidence", "ratio"}, {"swapped_views", "count"}})
      q.setUnit(metric, unit);

    const auto sideWanted = [&](int s) { return sideInSequence(seq, s); };
    // raw[s][f]: the triangulated joints; conf[s][f][j]: their confidence.
    std::vector<std::vector<hands::JointFrame>> raw(2, std::vector<hands::JointFrame>(static_cast<std::size_t>(N)));
    std::vector<std::vector<std::array<double, 21>>> conf(2, std::vector<std::array<double, 21>>(static_cast<std::size_t>(N)));
    // A range run keeps the other frames: the earlier joints feed the smoothing around the
    // range (confidence 1), and the earlier smoothed values are written back outside it.
    const std::vector<std::size_t> shape{2, static_cast<std::size_t>(N), 21, 3};
    std::vector<float> rawOut(static_cast<std::size_t>(2 * N * 21 * 3), -1.0f), smoothOut = rawOut;
    if (ctx.frames.size() < N) {
      keepEarlier(ctx.processed() / folder() / "mp_joints_3d_raw.npy", shape, rawOut, report);
      keepEarlier(ctx.processed() / folder() / "mp_joints_3d_interpolated.npy", shape, smoothOut, report);
    }
    for (int s = 0; s < 2; ++s)
      for (int f = 0; f < N; ++f) {
        if (ctx.frames.contains(f)) continue;
        for (int j = 0; j < 21; ++j) {
          const float* p = &rawOut[((static_cast<std::size_t>(s) * N + f) * 21 + j) * 3];
          if (p[0] == -1.0f && p[1] == -1.0f && p[2] == -1.0f) continue;
          raw[static_cast<std::size_t>(s)][static_cast<std::size_t>(f)][static_cast<std::size_t>(j)] = Eigen::Vector3d(p[0], p[1], p[2]);
          conf[static_cast<std::size_t>(s)][static_cast<std::size_t>(f)][static_cast<std::size_t>(j)] = 1.0;
        }
      }
    for (int f = ctx.frames.begin; f < ctx.frames.end; ++f) {
      if (ctx.cancelled()) return report;
      auto frameResult = triangulateFrame(triangulator, marks, viewOf, f);
      // An annotator's swap: before smoothing, so each hand's trajectory is smoothed as one.
      if (bothSides && constraints.swapped(f)) {
        std::swap(frameResult.hands[0], frameResult.hands[1]);
        std::swap(frameResult.detected[0], frameResult.detected[1]);
      }
      for (int s = 0; s < 2; ++s) {
        if (!sideWanted(s)) continue;
        const auto& hand = frameResult.hands[static_cast<std::size_t>(s)];
        int joints = 0, views = 0;
        double err = 0, c = 0;
        for (int j = 0; j < 21; ++j) {
          const auto& p = hand[static_cast<std::size_t>(j)];
          if (!p.ok) continue;
          raw[static_cast<std::size_t>(s)][static_cast<std::size_t>(f)][static_cast<std::size_t>(j)] = p.point;
          conf[static_cast<std::size_t>(s)][static_cast<std::size_t>(f)][static_cast<std::size_t>(j)] = p.confidence;
          ++joints;
          views += static_cast<int>(p.views.size());
          err += p.rms_px;
          c += p.confidence;
        }
        if (joints == 0) {
          report.failures.push_back({f, kHandSides[s], frameResult.detected[static_cast<std::size_t>(s)] ? "no joint seen in two agreeing views"
                                                                                                     : "no landmarks of this hand in any view"});
          continue;
        }
        q.set(kHandSides[s], "joints", f, joints);
        q.set(kHandSides[s], "views", f, double(views) / joints);
        q.set(kHandSides[s], "reprojection", f, err / joints);
        q.set(kHandSides[s], "confidence", f, c / joints);
        q.set(kHandSides[s], "swapped_views", f, frameResult.swapped);
      }
      if (ctx.progress) ctx.progress(f - ctx.frames.begin + 1, ctx.frames.size(), "triangulating");
    }

    for (int s = 0; s < 2; ++s) {
      if (!sideWanted(s)) continue;
      const auto smooth = hands::fillAndSmooth(raw[static_cast<std::size_t>(s)], trajectory, &conf[static_cast<std::size_t>(s)]);
      for (int f = ctx.frames.begin; f < ctx.frames.end; ++f)
        for (int j = 0; j < 21; ++j) {
          const std::size_t at = ((static_cast<std::size_t>(s) * N + f) * 21 + j) * 3;
          for (int a = 0; a < 3; ++a) rawOut[at + a] = smoothOut[at + a] = -1.0f;
          if (const auto& p = raw[static_cast<std::size_t>(s)][static_cast<std::size_t>(f)][static_cast<std::size_t>(j)])
            for (int a = 0; a < 3; ++a) rawOut[at + a] = static_cast<float>((*p)[a]);
          if (const auto& p = smooth[static_cast<std::size_t>(f)][static_cast<std::size_t>(j)])
            for (int a = 0; a < 3; ++a) smoothOut[at + a] = static_cast<float>((*p)[a]);
        }
    }
    report.outputs.add(ctx.processed() / folder() / "mp_joints_3d_raw.npy", io::serializeNpy(io::NpyArray::from<float>(shape, rawOut)));
    report.outputs.add(ctx.processed() / folder() / "mp_joints_3d_interpolated.npy", io::serializeNpy(io::NpyArray::from<float>(shape, smoothOut)));
    report.quality = std::move(q);
    return report;
  }

 private:
  struct FrameResult {
    std::array<std::array<hands::TriangulatedPoint, 21>, 2> hands;
    std::array<bool, 2> detected{};
    int swapped = 0;
  };

  static FrameResult triangulateFrame(const hands::KeypointTriangulator& tri, const HandLandmarks& marks, const std::vector<int>& viewOf, int f) {
    const int V = static_cast<int>(viewOf.size());
    // swap[c]: camera c's two hands are read the other way round.
    std::vector<bool> swap(static_cast<std::size_t>(V), false);
    auto pixel = [&](int c, int s, int j) -> const std::optional<Eigen::Vector2d>& {
      return marks.at(viewOf[static_cast<std::size_t>(c)], swap[static_cast<std::size_t>(c)] ? 1 - s : s, f, j);
    };
    auto solve = [&](FrameResult& r) {
      for (int s = 0; s < 2; ++s)
        for (int j = 0; j < 21; ++j) {
          std::vector<hands::Observation> obs;
          for (int c = 0; c < V; ++c)
            if (const auto& p = pixel(c, s, j)) obs.push_back({c, *p});
          r.detected[static_cast<std::size_t>(s)] = r.detected[static_cast<std::size_t>(s)] || !obs.empty();
          r.hands[static_cast<std::size_t>(s)][static_cast<std::size_t>(j)] = tri.triangulate(obs);
        }
    };
    FrameResult r;
    solve(r);
    // A view whose detector swapped the hands agrees with the other hand's 3D joints: count
    // the agreeing joints both ways and take it back when swapped reads better.
    const double limit2 = tri.params().inlier_px * tri.params().inlier_px;
    auto agreement = [&](int c, bool swapped) {
      int n = 0;
      for (int s = 0; s < 2; ++s)
        for (int j = 0; j < 21; ++j) {
          const auto& p = marks.at(viewOf[static_cast<std::size_t>(c)], swapped ? 1 - s : s, f, j);
          const auto& X = r.hands[static_cast<std::size_t>(s)][static_cast<std::size_t>(j)];
          if (!p || !X.ok) continue;
          const auto proj = tri.cameras()[static_cast<std::size_t>(c)].projectWorld(X.point);
          if (proj && (proj->head<2>() - *p).squaredNorm() <= limit2) ++n;
        }
      return n;
    };
    bool any = false;
    for (int c = 0; c < V; ++c)
      if (agreement(c, true) > agreement(c, false)) swap[static_cast<std::size_t>(c)] = true, any = true;
    if (any) {
      FrameResult again;
      solve(again);
      again.swapped = static_cast<int>(std::count(swap.begin(), swap.end(), true));
      return again;
    }
    return r;
  }
};

}  // namespace

std::unique_ptr<Stage> makeHandTriangulateStage() { return std::make_unique<HandTriangulateStage>(); }

}  // namespace hocap::pipeline
