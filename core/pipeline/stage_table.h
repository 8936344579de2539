#pragma once
// The one table of the pipeline's stages (architecture.md's order): what each is called, where
// its results and records go, whether a cluster runs it in chunks of frames and whether `all`
// includes it. The stage order, the command line's help and errors, makeStage and the chunk
// plan all read it, so a new stage is one row here.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "pipeline/stage_names.h"

namespace hocap::pipeline {

class Stage;

struct StageInfo {
  std::string_view name;           // stage::k...
  std::string_view folder;         // under processed/
  std::string_view record_folder;  // run.json and quality.json, when two stages share a folder
  bool in_chunks = false;          // frame-local: a cluster splits it into overlapping chunks
  bool in_all = true;              // hand-calibrate runs on request only
  std::unique_ptr<Stage> (*make)() = nullptr;
};

// Every stage, in pipeline order.
const std::vector<StageInfo>& stageTable();
// The row of a stage; nullptr for an unknown name.
const StageInfo* stageInfo(std::string_view name);
// "segment, hand-detect, ..., labels": for help texts and errors.
std::string stageNamesText();

}  // namespace hocap::pipeline
