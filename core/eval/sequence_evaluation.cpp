#include "eval/sequence_evaluation.h"

#include <algorithm>
#include <cstdio>

#include "eval/object_keypoints.h"
#include "eval/pose_metrics.h"
#include "io/format_error.h"
#include "objects/object_registry.h"
#include "io/layout_paths.h"

namespace hocap::eval {
namespace fs = std::filesystem;
namespace {

constexpr std::size_t kAddPoints = 1000;  // ADD-S is quadratic in the points: a spread subsample

std::string thresholdKey(double t) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%.2f", t);
  return buf;
}

nlohmann::json statsJson(const TrackErrors& t) {
  const auto s = statsOf(t.values);
  return {{"mean_px", s.mean}, {"std_px", s.std}, {"median_px", s.median}, {"n", s.n}, {"missing", t.missing}};
}

// ADD, ADD-S and pose errors of each object, MPJPE per hand, against the truth; per frame too.
// The rotation error is up to the object's symmetry, and "add(-s)_auc" is the YCB-Video
// convention: ADD for an object without symmetry, ADD-S for one with.
void measure3D(const io::Sequence& seq, const pipeline::SceneMeshes& scene, const AnnotationSet& truth,
               const std::map<std::string, objects::Symmetry>& symmetries, StageEvaluation& st, nlohmann::json& objectsOut,
               nlohmann::json& handsOut) {
  const int N = seq.numFrames();
  const int K = static_cast<int>(seq.objects.size());
  st.add_by_frame.assign(static_cast<std::size_t>(K), std::vector<std::optional<double>>(static_cast<std::size_t>(N)));
  for (int k = 0; k < K; ++k) {
    const auto pts = modelSubsample(scene.object(k).vertices, kAddPoints);
    const auto& id = seq.objects[static_cast<std::size_t>(k)].id;
    const objects::Symmetry symmetry = symmetries.count(id) ? symmetries.at(id) : objects::Symmetry{};
    std::vector<double> add, adds, rot, trans;
    std::size_t missing = 0;
    for (int f = 0; f < N; ++f) {
      const auto& gt = truth.poses.objects[static_cast<std::size_t>(k)][static_cast<std::size_t>(f)];
      if (!gt) continue;
      const auto& est = st.set.poses.objects[static_cast<std::size_t>(k)][static_cast<std::size_t>(f)];
      if (!est) {
        // A frame without an estimate fails at every threshold (BOP's rule for missed objects).
        add.push_back(1e9), adds.push_back(1e9), ++missing;
        continue;
      }
      add.push_back(addError(pts, *est, *gt));
      adds.push_back(addsError(pts, *est, *gt));
      rot.push_back(rotationErrorDeg(*est, *gt, symmetry));
      trans.push_back(translationError(*est, *gt) * 1000);
      st.add_by_frame[static_cast<std::size_t>(k)][static_cast<std::size_t>(f)] = add.back();
    }
    const bool symmetric = symmetry.kind != objects::Symmetry::Kind::None;
    objectsOut[id] = {{"add_auc", accuracyAuc(add)},
                      {"adds_auc", accuracyAuc(adds)},
                      {"add(-s)_auc", accuracyAuc(symmetric ? adds : add)},
                      {"symmetry", objects::describeSymmetry(symmetry)},
                      {"rot_deg_median", statsOf(rot).median},
                      {"trans_mm_median", statsOf(trans).median},
                      {"frames", add.size()},
                      {"missing", missing}};
  }
  for (int s = 0; s < 2; ++s) {
    auto& series = st.mpjpe_by_frame[static_cast<std::size_t>(s)];
    series.assign(static_cast<std::size_t>(N), std::nullopt);
    std::vector<double> perFrame, rootAligned;
    for (int f = 0; f < N; ++f) {
      const auto& gt = truth.joints[static_cast<std::size_t>(s)][static_cast<std::size_t>(f)];
      const auto& est = st.set.joints[static_cast<std::size_t>(s)][static_cast<std::size_t>(f)];
      if (!gt || !est) continue;
      double e = 0, r = 0;
      const Eigen::Vector3d shift = (*gt)[0] - (*est)[0];  // the benchmark aligns the wrists
      for (int j = 0; j < 21; ++j) {
        e += ((*est)[static_cast<std::size_t>(j)] - (*gt)[static_cast<std::size_t>(j)]).norm() / 21;
        r += ((*est)[static_cast<std::size_t>(j)] + shift - (*gt)[static_cast<std::size_t>(j)]).norm() / 21;
      }
      perFrame.push_back(e), rootAligned.push_back(r);
      series[static_cast<std::size_t>(f)] = e;
    }
    if (perFrame.empty()) continue;
    nlohmann::json pck = nlohmann::json::object();
    for (const double t : kPckThresholds) pck[thresholdKey(t)] = st.errors.pck[static_cast<std::size_t>(s)].pck(t);
    handsOut[s == 0 ? "right" : "left"] = {{"mpjpe_mm", statsOf(perFrame).mean * 1000},
                                           {"mpjpe_root_aligned_mm", statsOf(rootAligned).mean * 1000},
                                           {"pck", pck},
                                           {"frames", perFrame.size()}};
  }
}

}  // namespace

SequenceEvaluation evaluateSequence(const io::Sequence& seq, const EvalOptions& options) {
  SequenceEvaluation out;
  const pipeline::SceneMeshes scene(seq, options.mano_dir);
  const int K = static_cast<int>(seq.objects.size());
  std::vector<std::string> ids;
  for (const auto& obj : seq.objects) ids.push_back(obj.id);
  const auto records = objects::registeredRecords(ids, options.registry);
  std::map<std::string, objects::Symmetry> symmetries;
  std::vector<std::vector<Eigen::Vector3d>> keypoints;
  for (int k = 0; k < K; ++k) {
    const auto& obj = seq.objects[static_cast<std::size_t>(k)];
    const auto it = records.find(obj.id);
    symmetries[obj.id] = it == records.end() ? objects::Symmetry{} : it->second.symmetry;
    keypoints.push_back(objectKeypoints(obj.cleaned_mesh, scene.object(k), it == records.end() ? std::vector<int>{} : it->second.keypoint_vertices));
  }

  const AnnotationSet truth = readGroundTruthSet(seq);
  out.has_ground_truth = truth.present;
  Reference2D reference;
  if (!options.labels.empty()) reference = readValidationLabels(options.labels, seq, keypoints);
  else if (truth.present) reference = referenceFromGroundTruth(seq, truth, keypoints, options.min_visible_px);
  else
    throw io::FormatError(seq.folder / io::paths::kGroundTruth, "no ground truth and no --labels: nothing to measure against (without either, "
                                                       "`hocap eval` reports self-consistency)");
  out.reference = reference.source;

  const ObjectFields fields(scene, options.cache_dir);
  const auto& gridPtrs = fields.grids();

  nlohmann::json j{{"sequence", seq.folder.string()},
                   {"reference", reference.source},
                   {"labelled_images", reference.images.size()},
                   {"paper_px", {{"object", kPaperObjectPx}, {"left", kPaperLeftPx}, {"right", kPaperRightPx}}},
                   {"stages", nlohmann::json::object()},
                   {"objects_by_stage", nlohmann::json::object()},
                   {"hands_by_stage", nlohmann::json::object()},
                   {"penetration_mm_by_stage", nlohmann::json::object()}};
  for (const auto stage : kPipelineStages) {
    StageEvaluation st;
    st.stage = stage;
    st.set = readStageSet(seq, options.root, stage, scene);
    st.present = st.set.present;
    if (st.present) {
      st.errors = measure2D(seq, reference, st.set);
      st.penetration = penetrationOf(st.set, scene, gridPtrs);
      auto& table = j["stages"][stageKey(stage)];
      for (const char* t : {"object", "left", "right"}) table[t] = statsJson(st.errors.tracks.at(t));
      table["files"] = nlohmann::json::array();
      for (const auto& f : st.set.files) table["files"].push_back(f.string());
      j["penetration_mm_by_stage"][stageKey(stage)] = meanPenetration(st.penetration) * 1000;
      nlohmann::json objects = nlohmann::json::object(), hands = nlohmann::json::object();
      if (truth.present) measure3D(seq, scene, truth, symmetries, st, objects, hands);
      else
        for (int s = 0; s < 2; ++s) {
          nlohmann::json pck = nlohmann::json::object();
          for (const double t : kPckThresholds) pck[thresholdKey(t)] = st.errors.pck[static_cast<std::size_t>(s)].pck(t);
          hands[s == 0 ? "right" : "left"] = {{"pck", pck}};
        }
      j["objects_by_stage"][stageKey(stage)] = objects;
      j["hands_by_stage"][stageKey(stage)] = hands;
    }
    out.stages.push_back(std::move(st));
  }
  // The contract's top-level figures are the final annotation's: the last stage that ran.
  for (auto it = out.stages.rbegin(); it != out.stages.rend(); ++it)
    if (it->present) {
      j["final_stage"] = stageKey(it->stage);
      j["objects"] = j["objects_by_stage"][stageKey(it->stage)];
      j["hands"] = j["hands_by_stage"][stageKey(it->stage)];
      break;
    }
  const auto& pen = j["penetration_mm_by_stage"];
  j["penetration_mm"] = {{"before", pen.contains("sdf") ? pen["sdf"] : nlohmann::json()},
                         {"after", pen.contains("joint") ? pen["joint"] : nlohmann::json()}};
  if (truth.present) {
    out.truth_penetration = penetrationOf(truth, scene, gridPtrs);
    j["penetration_mm"]["ground_truth"] = meanPenetration(*out.truth_penetration) * 1000;
  }
  out.json = std::move(j);
  return out;
}

}  // namespace hocap::eval
