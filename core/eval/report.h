#pragma once
// `hocap eval --report DIR`: one HTML page with PNG plots, for people who would rather look than
// read: the paper's table, error histograms per stage, error over time per object and hand, the
// self-consistency signs over time, and the worst frames as overlay thumbnails.
#include <filesystem>
#include <vector>

#include "eval/annotation_compare.h"
#include "eval/calibration_check.h"
#include "eval/self_consistency.h"
#include "eval/sequence_evaluation.h"

namespace hocap::eval {

struct ReportInputs {
  const io::Sequence* sequence = nullptr;
  const pipeline::SceneMeshes* scene = nullptr;
  const AnnotationSet* final_set = nullptr;          // drawn in the thumbnails
  const SequenceEvaluation* evaluation = nullptr;    // optional: with ground truth or labels
  const SelfConsistency* consistency = nullptr;      // optional
  const AnnotationComparison* against = nullptr;     // optional
  const CalibrationCheck* calibration = nullptr;     // optional
  std::filesystem::path against_dir;
};

// Writes DIR/index.html and its PNGs (atomically, each); returns the files written.
std::vector<std::filesystem::path> writeReport(const std::filesystem::path& dir, const ReportInputs& in);

}  // namespace hocap::eval
