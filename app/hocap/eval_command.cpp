// `hocap eval SEQ [--labels FILE.json] [--against DIR] [--report DIR] [--json]`: how good the
// annotation of a sequence is. Against ground truth or validation labels: the paper's table per
// stage and the benchmark's 3D measures. Always: the self-consistency signs (no truth needed),
// the calibration check, and with --against a frame-by-frame comparison with another set.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "commands.h"
#include "eval/annotation_compare.h"
#include "eval/calibration_check.h"
#include "eval/report.h"
#include "eval/self_consistency.h"
#include "eval/sequence_evaluation.h"
#include "io/format_error.h"
#include "io/image_io.h"
#include "io/sequence.h"
#include "objects/object_registry.h"
#include "pipeline/runner.h"
#include "io/layout_paths.h"

namespace hocap::cli {
namespace {
namespace fs = std::filesystem;

struct EvalArgs {
  std::string sequence;
  std::string labels;
  std::string against;
  std::string report;
  std::string workspace;
  std::string manoDir;
  bool json = false;
};

void printTable(const eval::SequenceEvaluation& ev) {
  const auto& j = ev.json;
  std::printf("2D error against %s, px: mean (std) over %zu labelled images\n", ev.reference.c_str(), j["labelled_images"].get<std::size_t>());
  std::printf("%-18s %-18s %-18s %-18s\n", "stage", "object", "left hand", "right hand");
  for (const auto& st : ev.stages) {
    if (!st.present) {
      std::printf("%-18s (no results)\n", eval::stageLabel(st.stage));
      continue;
    }
    std::printf("%-18s", eval::stageLabel(st.stage));
    for (const char* t : {"object", "left", "right"}) {
      const auto& s = j["stages"][eval::stageKey(st.stage)][t];
      char cell[64];
      std::snprintf(cell, sizeof cell, "%.2f (%.2f)", s["mean_px"].get<double>(), s["std_px"].get<double>());
      std::printf(" %-18s", cell);
    }
    std::printf("\n");
  }
  std::printf("%-18s %-18.2f %-18.2f %-18.2f\n", "paper (joint)", eval::kPaperObjectPx, eval::kPaperLeftPx, eval::kPaperRightPx);
  if (ev.has_ground_truth) {
    std::printf("\nobjects (final stage %s)      ADD AUC  ADD-S AUC  rot median  trans median\n", j["final_stage"].get<std::string>().c_str());
    for (const auto& [id, o] : j["objects"].items())
      std::printf("  %-28s %7.2f  %9.2f  %7.3f deg  %7.2f mm\n", id.c_str(), o["add_auc"].get<double>(), o["adds_auc"].get<double>(),
                  o["rot_deg_median"].get<double>(), o["trans_mm_median"].get<double>());
    std::printf("hands                         MPJPE    PCK@0.05  @0.10  @0.15  @0.20\n");
    for (const auto& [side, h] : j["hands"].items())
      std::printf("  %-28s %5.2f mm  %6.1f%% %6.1f%% %6.1f%% %6.1f%%\n", side.c_str(), h["mpjpe_mm"].get<double>(), 100 * h["pck"]["0.05"].get<double>(),
                  100 * h["pck"]["0.10"].get<double>(), 100 * h["pck"]["0.15"].get<double>(), 100 * h["pck"]["0.20"].get<double>());
  }
  std::printf("penetration, mean deepest vertex per hand-frame (mm):");
  for (const auto stage : eval::kPipelineStages)
    if (j["penetration_mm_by_stage"].contains(eval::stageKey(stage)))
      std::printf(" %s %.2f", eval::stageLabel(stage), j["penetration_mm_by_stage"][eval::stageKey(stage)].get<double>());
  if (j["penetration_mm"].contains("ground_truth")) std::printf(", ground truth %.2f", j["penetration_mm"]["ground_truth"].get<double>());
  std::printf("\n");
}

int runEval(const EvalArgs& a) {
  const auto load = io::loadSequence(a.sequence);
  if (!load.sequence) {
    for (const auto& p : load.problems) std::cerr << "hocap eval: " << p.file << ": " << p.message << "\n";
    return 2;
  }
  for (const auto& p : load.problems) std::cerr << "warning: " << p.file << ": " << p.message << "\n";
  const auto& seq = *load.sequence;
  const fs::path root = a.workspace.empty() ? seq.folder : fs::path(a.workspace);
  try {
    const pipeline::SceneMeshes scene(seq, a.manoDir);
    // The annotation judged without truth: the last stage that ran, else a root annotation.
    std::optional<eval::AnnotationSet> final;
    for (const auto stage : {eval::PipelineStage::Joint, eval::PipelineStage::Sdf})
      if (auto s = eval::readStageSet(seq, root, stage, scene); s.present) {
        final = std::move(s);
        break;
      }
    if (!final)
      if (auto s = eval::readRootSet(seq, seq.folder, scene); s.present) final = std::move(s);
    if (!final) {
      std::cerr << "hocap eval: " << (root / io::paths::kProcessed).string() << ": no object or hand poses (run `hocap run " << a.sequence << "` first)\n";
      return 2;
    }
    nlohmann::json out{{"sequence", seq.folder.string()}, {"judged", final->name}};
    std::optional<eval::SequenceEvaluation> evaluation;
    if (!a.labels.empty() || fs::exists(seq.folder / io::paths::kGroundTruth)) {
      std::cerr << "hocap eval: measuring against " << (a.labels.empty() ? "the ground truth" : a.labels) << "\n";
      evaluation = eval::evaluateSequence(seq, {root, a.labels, a.manoDir, pipeline::defaultCacheDir(), 500, {}});
      out.update(evaluation->json);
    }
    // Penetration of the judged set, for the self-consistency signs.
    eval::PenetrationSeries penetration;
    if (evaluation) {
      for (const auto& st : evaluation->stages)
        if (st.present && st.set.name == final->name) penetration = st.penetration;
    }
    if (penetration[0].empty()) {
      const eval::ObjectFields fields(scene, pipeline::defaultCacheDir());
      penetration = eval::penetrationOf(*final, scene, fields.grids());
    }
    const auto consistency = eval::selfConsistency(seq, root, *final, penetration);
    out["self_consistency"] = consistency.toJson();
    const auto calibration = eval::checkCalibration(seq);
    out["calibration"] = calibration.toJson();
    std::optional<eval::AnnotationComparison> against;
    if (!a.against.empty()) {
      const auto other = eval::readRootSet(seq, a.against, scene);
      if (!other.present) {
        std::cerr << "hocap eval: " << a.against << ": no poses_o.npy or poses_m.npy at its root to compare with\n";
        return 2;
      }
      against = eval::compareAnnotations(seq, scene, *final, other);
      out["against"] = against->toJson();
      out["against"]["folder"] = a.against;
    }
    if (!a.report.empty()) {
      eval::ReportInputs in;
      in.sequence = &seq;
      in.scene = &scene;
      in.final_set = &*final;
      in.evaluation = evaluation ? &*evaluation : nullptr;
      in.consistency = &consistency;
      in.against = against ? &*against : nullptr;
      in.calibration = &calibration;
      in.against_dir = a.against;
      const auto files = eval::writeReport(a.report, in);
      out["report"] = (fs::path(a.report) / "index.html").string();
      std::cerr << "hocap eval: report " << (fs::path(a.report) / "index.html").string() << " (" << files.size() << " files)\n";
    }

    if (a.json) {
      std::cout << out.dump(2) << "\n";
      return 0;
    }
    if (evaluation) printTable(*evaluation);
    else std::printf("no ground truth and no --labels: self-consistency only (annotation: %s)\n", final->name.c_str());
    std::printf("\nself-consistency of %s: %zu flagged frames; worst:", final->name.c_str(), consistency.flagged.size());
    for (std::size_t i = 0; i < 5 && i < consistency.worst_frames.size(); ++i)
      std::printf(" %d (%.1f)", consistency.worst_frames[i], consistency.score[static_cast<std::size_t>(consistency.worst_frames[i])]);
    std::printf("\ncalibration check: ");
    if (calibration.suspects.empty()) std::printf("all %zu cameras agree on the table plane and with each other\n", calibration.planes.size());
    else {
      std::printf("suspect cameras:");
      for (const auto& s : calibration.suspects) std::printf(" %s", s.c_str());
      std::printf("\n");
    }
    if (against) {
      std::printf("against %s: worst frames:", a.against.c_str());
      for (std::size_t i = 0; i < 5 && i < against->worst_frames.size(); ++i)
        std::printf(" %d (%.1f mm)", against->worst_frames[i], against->frame_difference[static_cast<std::size_t>(against->worst_frames[i])]);
      std::printf("\n");
    }
    return 0;
  } catch (const io::FormatError& e) {
    std::cerr << "hocap eval: " << e.what() << "\n";
    return 2;
  } catch (const objects::RegistryError& e) {
    std::cerr << "hocap eval: " << e.what() << " (the object registry gives the objects' symmetries)\n";
    return 2;
  }
}

}  // namespace

CommandRunner addEvalCommand(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  auto* cmd = app.add_subcommand("eval", "measure annotation quality: the paper's table, 3D errors, self-consistency, a report");
  cmd->add_option("SEQ", a->sequence, "sequence folder")->required();
  cmd->add_option("--labels", a->labels, "validation labels JSON (2D points per image) to measure against instead of the ground truth");
  cmd->add_option("--against", a->against, "another annotation of the sequence (poses_o.npy / poses_m.npy at its root) to compare with");
  cmd->add_option("--report", a->report, "write an HTML report with plots to this folder");
  cmd->add_option("--workspace", a->workspace, "where `hocap run --workspace` wrote the results");
  cmd->add_option("--mano-dir", a->manoDir, "folder with the MANO model files");
  cmd->add_flag("--json", a->json, "one JSON document on stdout");
  return [a] { return runEval(*a); };
}

}  // namespace hocap::cli
