#pragma once
// `hocap eval` with something to measure against: the paper's table (mean and std of the 2D
// error of object keypoints and of each hand's joints, at each pipeline stage) against the
// ground truth or a person's validation labels, and with ground truth the 3D measures of the
// HO-Cap benchmark (ADD/ADD-S AUC, rotation and translation errors, MPJPE, PCK) and the
// penetration of hands into objects before and after the joint refinement.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "eval/annotation_sets.h"
#include "eval/errors_2d.h"
#include "eval/penetration.h"

namespace hocap::eval {

struct EvalOptions {
  std::filesystem::path root;        // where the stage results are (sequence or --workspace)
  std::filesystem::path labels;      // validation labels; empty: the ground truth
  std::filesystem::path mano_dir;    // as `hocap run --mano-dir`
  std::filesystem::path cache_dir;   // the baked SDF grids
  int min_visible_px = 500;
  // The object registry whose symmetries the rotation error and ADD(-S) use; empty: the
  // user's default, as the pipeline's pose fusion.
  std::filesystem::path registry;
};

struct StageEvaluation {
  PipelineStage stage = PipelineStage::Initial;
  bool present = false;
  AnnotationSet set;
  Errors2D errors;
  PenetrationSeries penetration;
  // With ground truth, per frame: [object k] ADD (m); [side] MPJPE (m).
  std::vector<std::vector<std::optional<double>>> add_by_frame;
  std::array<std::vector<std::optional<double>>, 2> mpjpe_by_frame;
};

struct SequenceEvaluation {
  std::string reference;  // "ground truth" or the labels file
  bool has_ground_truth = false;
  std::vector<StageEvaluation> stages;  // Initial, SDF-refined, Jointly refined
  std::optional<PenetrationSeries> truth_penetration;
  nlohmann::json json;  // the contract's eval shape
};

// Throws io::FormatError naming the file when there is neither ground truth nor labels, or a
// file is malformed; a stage whose files are missing is reported as not present.
SequenceEvaluation evaluateSequence(const io::Sequence& seq, const EvalOptions& options);

// The paper's final figures (Table 3, jointly refined, px), for the side-by-side print.
inline constexpr double kPaperObjectPx = 3.42, kPaperLeftPx = 4.58, kPaperRightPx = 3.82;

}  // namespace hocap::eval
