#pragma once
// A stage of the annotation pipeline: a function of (inputs, parameters, frame range) that
// returns its results plus per-frame quality and failures. The GUI and the CLI run the same
// Stage objects, so a GUI re-run of frames 120-180 is `hocap run SEQ --stages X --frames 120:181`.
#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "detect/external_worker.h"
#include "io/sequence.h"
#include "pipeline/frame_range.h"
#include "pipeline/quality.h"
#include "pipeline/stage_outputs.h"
#include "io/layout_paths.h"

namespace hocap::pipeline {

// done, total, what is being done; called from the stage's thread(s).
using ProgressFn = std::function<void(int, int, const std::string&)>;

struct StageContext {
  const io::Sequence* sequence = nullptr;
  std::filesystem::path root;  // where <seq>/ outputs go: the sequence folder, or --workspace
  FrameRange frames;
  int threads = 2;
  bool redetect = false;
  bool overwrite = false;
  int hand_window = 0;  // hand-fit's window pass of (a): frames each side, 0 = off
  std::filesystem::path mano_dir;
  std::filesystem::path cache_dir;  // baked SDF grids and the like
  // The object registry whose symmetries pose fusion uses; empty: the user's default
  // (objects::ObjectRegistry::defaultPath, $HOCAP_REGISTRY first).
  std::filesystem::path registry;
  // Which masks the stages after `segment` read: "sam2", "studio" (the built-in segmenter's),
  // or empty for the default, sam2 where it exists, else studio.
  std::string mask_source;
  // A lab's own models behind the external-worker protocol (`--worker KIND=COMMAND`); the
  // stages whose job a configured worker does use it instead of their built-in method.
  std::vector<detect::WorkerConfig> workers;
  const detect::WorkerConfig* worker(detect::WorkerKind kind) const {
    for (const auto& w : workers)
      if (w.kind == kind) return &w;
    return nullptr;
  }
  // Users' parameter overrides, {"<stage>": {"<key>": value}} (stage_params.h): the GUI's
  // pipeline panel and `hocap run --param` fill it; stages read it through paramOr.
  nlohmann::json params = nlohmann::json::object();
  ProgressFn progress;
  const std::atomic<bool>* cancel = nullptr;

  std::filesystem::path processed() const { return root / io::paths::kProcessed; }
  bool cancelled() const { return cancel && cancel->load(); }
  // A file under processed/ of the workspace, falling back to the sequence's own (read-only
  // datasets keep their inputs where they are).
  std::filesystem::path input(const std::filesystem::path& relativeToSeq) const;
};

struct FrameFailure {
  int frame = -1;
  std::string track;   // object id, "right", "left", or empty for the whole frame
  std::string reason;
};

struct StageReport {
  StageOutputs outputs;                  // written only when the stage succeeds
  std::vector<FrameFailure> failures;    // frames that could not be computed, with why
  std::vector<std::filesystem::path> inputs;
  nlohmann::json parameters = nlohmann::json::object();
  std::optional<QualityTable> quality;
};

class Stage {
 public:
  virtual ~Stage() = default;
  virtual std::string name() const = 0;  // as on the command line: stage::kObjectTrack
  // Under processed/: "object_pose_solver"; a stage of the table (stage_table.h) has its row's.
  virtual std::string folder() const;
  // Where run.json and quality.json go, under processed/: the output folder, unless two
  // stages share one (hand-detect and hand-triangulate both write to hand_detection/).
  virtual std::string recordFolder() const;
  // Throws on failures that stop the whole stage; per-frame problems go into the report.
  virtual StageReport run(const StageContext& context) = 0;
};

}  // namespace hocap::pipeline
