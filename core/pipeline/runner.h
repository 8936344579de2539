#pragma once
// Runs stages in the pipeline's order and writes what every run must leave behind:
// processed/<stage folder>/run.json (tool version, parameters, input files with sizes and
// mtimes, frame range, start and end time, per-frame failures) and quality.json.
#include <memory>
#include <string>
#include <vector>

#include "pipeline/stage.h"

namespace hocap::pipeline {

// The stage names in pipeline order (architecture.md).
const std::vector<std::string>& stageOrder();
// A stage object by name; nullptr if the name is unknown or the stage is not built yet.
std::unique_ptr<Stage> makeStage(const std::string& name);
// "all" or a comma-separated list; throws std::invalid_argument naming an unknown stage.
std::vector<std::string> parseStageList(const std::string& list);
// parseStageList for one recording: `all` on a recording without a HoloLens (RealSense only,
// e.g. a bag import) leaves its stage out rather than failing there and stopping before the
// labels; `note` then says so, naming meta.yaml.
std::vector<std::string> stagesFor(const io::Sequence& seq, const std::string& list, std::string* note = nullptr);

struct StageRun {
  std::string stage;
  bool ok = false;
  std::string error;  // when !ok
  // The stage stopped on a file that is there but could not be read (io::FormatError naming
  // it): the command line's "bad input", exit 2, rather than a stage that could not run (1).
  bool bad_input = false;
  int failed_frames = 0;
  double seconds = 0;
  std::filesystem::path run_json;
  std::filesystem::path backup;
};

// One stage: run, then (only on success) commit outputs, quality.json and run.json.
StageRun runStage(Stage& stage, const StageContext& context);

// Where baked SDF grids and the like are kept between runs: $XDG_CACHE_HOME/hocap-studio, else
// ~/.cache/hocap-studio, else the temp folder. Every command that needs the grids shares it.
std::filesystem::path defaultCacheDir();

}  // namespace hocap::pipeline
