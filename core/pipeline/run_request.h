#pragma once
// What a user asks to run, whichever way they ask: `hocap run`'s options, the pipeline panel's
// form and settings, `hocap-studio --run`, the demo, the cluster's job scripts and the
// benchmarks all fill a RunRequest, and makeContext is the one place it becomes the
// StageContext the stages read. A GUI run is therefore the CLI run with the same request, and
// a setting added here reaches every door at once.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pipeline/stage.h"

namespace hocap::pipeline {

struct RunRequest {
  std::string stages = "all";  // "all" or a comma-separated list, in any order
  std::string frames;          // half-open "A:B"; empty: every frame
  int threads = 0;             // 0: one per core (results do not depend on it)
  std::filesystem::path workspace;  // empty: outputs go under the recording's own folder
  nlohmann::json params = nlohmann::json::object();  // {"<stage>": {"<key>": value}}
  std::vector<std::string> workers;                  // "KIND=COMMAND", as --worker
  double worker_timeout_s = 60;
  std::filesystem::path registry;  // empty: the user's default registry
  std::string masks = "auto";      // auto, sam2 or studio
  bool redetect = false;
  bool overwrite = false;
  int hand_window = 0;
  std::filesystem::path mano_dir;
  std::filesystem::path cache_dir;  // empty: defaultCacheDir()

  // The request as `hocap run` options, without SEQ, --stages, --frames and --threads (the
  // cluster's scripts set those per chunk): a job runs what the submitter asked for.
  std::vector<std::string> runOptions() const;
};

// "segmenter=/opt/sam2/worker --checkpoint large": the kind, then the command split at spaces
// (no shell: a command needing quoting goes in a small wrapper script). Throws
// std::invalid_argument naming the option.
detect::WorkerConfig parseWorkerOption(const std::string& text, double timeoutS);

struct PreparedRun {
  std::vector<std::string> stages;  // in pipeline order, for this recording
  StageContext context;             // progress and cancel unset: the job sets its own
  std::string note;                 // e.g. "no HoloLens camera in ...: stage hololens left out"
};

// Everything checked before any stage runs: stage names, the frame range, parameters (names,
// types, ranges), masks, workers (the command exists), the constraints file. Throws
// std::invalid_argument for a request that cannot be (a usage error) and io::FormatError for a
// file that is there but unreadable (bad input). `sequence` must outlive the context.
PreparedRun prepareRun(const io::Sequence& sequence, const RunRequest& request);
StageContext makeContext(const io::Sequence& sequence, const RunRequest& request);

}  // namespace hocap::pipeline
