// `hocap run SEQ [--stages LIST|all] [--frames A:B] ...`: the pipeline's stages on a sequence
// or a frame range of it, the same Stage objects the GUI runs.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <mutex>
#include <optional>
#include <sstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "commands.h"
#include "io/format_error.h"
#include "io/sequence.h"
#include "pipeline/constraints.h"
#include "pipeline/runner.h"
#include "pipeline/stage_params.h"

namespace hocap::cli {
namespace {

struct RunArgs {
  std::string sequence;
  std::string stages = "all";
  std::string frames;
  int threads = 0;
  bool redetect = false;
  std::string manoDir;
  std::string workspace;
  bool overwrite = false;
  int handWindow = 0;
  std::vector<std::string> workers;  // KIND=COMMAND
  std::vector<std::string> params;   // STAGE.KEY=VALUE
  double workerTimeout = 60;
  std::string masks = "auto";
  bool json = false;
};

// `segmenter=/opt/sam2/worker --checkpoint large`: the kind, then the command split at spaces
// (no shell: a command needing quoting goes in a small wrapper script).
std::optional<detect::WorkerConfig> parseWorker(const std::string& text, double timeoutS, std::string& error) {
  const auto eq = text.find('=');
  const auto kind = eq == std::string::npos ? std::nullopt : detect::parseKind(text.substr(0, eq));
  if (!kind) {
    error = "--worker " + text + ": expected KIND=COMMAND with KIND segmenter, pose_estimator or hand_landmarker";
    return std::nullopt;
  }
  detect::WorkerConfig c;
  c.kind = *kind;
  std::istringstream words(text.substr(eq + 1));
  for (std::string w; words >> w;) c.command.push_back(w);
  if (c.command.empty()) {
    error = "--worker " + text + ": no command";
    return std::nullopt;
  }
  c.request_timeout = std::chrono::milliseconds(static_cast<long long>(timeoutS * 1000));
  return c;
}

int runRun(const RunArgs& a) {
  const auto load = io::loadSequence(a.sequence);
  if (!load.sequence) {
    for (const auto& p : load.problems) std::cerr << "hocap run: " << p.file << ": " << p.message << "\n";
    return 2;
  }
  // Other commands carry on past problems (missing frames or views are marked per frame).
  for (const auto& p : load.problems) std::cerr << "warning: " << p.file << ": " << p.message << "\n";
  const auto& seq = *load.sequence;
  std::vector<std::string> stages;
  pipeline::FrameRange range = pipeline::FrameRange::all(seq.numFrames());
  try {
    std::string note;
    stages = pipeline::stagesFor(seq, a.stages, &note);
    if (!note.empty()) std::cerr << "hocap run: " << note << "\n";
    if (!a.frames.empty()) range = pipeline::parseFrameRange(a.frames, seq.numFrames());
  } catch (const std::invalid_argument& e) {
    std::cerr << "hocap run: " << e.what() << "\n";
    return 2;
  }
  std::mutex printMutex;
  const bool tty = isatty(STDERR_FILENO);
  pipeline::StageContext ctx;
  ctx.sequence = &seq;
  ctx.root = a.workspace.empty() ? seq.folder : std::filesystem::path(a.workspace);
  ctx.frames = range;
  ctx.threads = a.threads > 0 ? a.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  ctx.redetect = a.redetect;
  ctx.overwrite = a.overwrite;
  ctx.hand_window = a.handWindow;
  ctx.mano_dir = a.manoDir;
  ctx.cache_dir = pipeline::defaultCacheDir();
  ctx.mask_source = a.masks == "auto" ? "" : a.masks;
  for (const auto& p : a.params) {
    try {
      pipeline::parseParamAssignment(p, ctx.params);
    } catch (const std::invalid_argument& e) {
      std::cerr << "hocap run: --param " << e.what() << "\n";
      return 2;
    }
  }
  // A malformed constraints file is bad input: said before any stage runs, not as a stage failure.
  try {
    pipeline::readConstraints(ctx.input(pipeline::kConstraintsFile), ctx.sequence->numFrames());
  } catch (const io::FormatError& e) {
    std::cerr << "hocap run: " << e.what() << "\n";
    return 2;
  }
  for (const auto& w : a.workers) {
    std::string error;
    const auto c = parseWorker(w, a.workerTimeout, error);
    if (!c) {
      std::cerr << "hocap run: " << error << "\n";
      return 2;
    }
    try {
      detect::ExternalWorker check(*c);  // the command exists and is executable
    } catch (const std::invalid_argument& e) {
      std::cerr << "hocap run: --worker: " << e.what() << "\n";
      return 2;
    }
    ctx.workers.push_back(*c);
    ctx.workers.back().stderr_log = ctx.processed() / "workers" / (detect::kindName(c->kind) + ".log");
    std::filesystem::create_directories(ctx.workers.back().stderr_log.parent_path());
  }
  nlohmann::json out{{"sequence", seq.folder.string()}, {"frames", {range.begin, range.end}}, {"parameters", ctx.params}, {"stages", nlohmann::json::array()}};
  int exitCode = 0;
  for (const auto& name : stages) {
    auto stage = pipeline::makeStage(name);
    int lastTenth = -1;
    ctx.progress = [&](int done, int total, const std::string& what) {
      std::lock_guard lock(printMutex);
      if (tty) {
        std::fprintf(stderr, "\r%s: %s %d/%d   ", name.c_str(), what.c_str(), done, total);
        if (done == total) std::fprintf(stderr, "\n");
      } else if (total > 0 && (done * 10 / total != lastTenth)) {
        lastTenth = done * 10 / total;
        std::fprintf(stderr, "%s: %s %d/%d\n", name.c_str(), what.c_str(), done, total);
      }
    };
    const auto r = pipeline::runStage(*stage, ctx);
    nlohmann::json j{{"stage", r.stage}, {"ok", r.ok}, {"failed_frames", r.failed_frames}, {"seconds", r.seconds}};
    if (!r.ok) j["error"] = r.error;
    else j["run_json"] = r.run_json.string();
    if (!r.backup.empty()) j["backup"] = r.backup.string();
    out["stages"].push_back(j);
    if (!a.json) {
      if (r.ok) std::cout << name << ": done in " << r.seconds << " s, " << r.failed_frames << " per-frame failures (" << r.run_json.string() << ")\n";
      else std::cout << name << ": FAILED: " << r.error << "\n";
    }
    if (!r.ok) {
      exitCode = r.bad_input ? 2 : 1;
      break;  // later stages need this one's results
    }
  }
  double total = 0;
  for (const auto& j : out["stages"]) total += j["seconds"].get<double>();
  out["total_seconds"] = total;
  if (a.json) std::cout << out.dump(2) << "\n";
  else if (out["stages"].size() > 1) {
    // The time table: where a whole run's minutes went, stage by stage.
    std::printf("\n%-18s %10s %8s %s\n", "stage", "seconds", "share", "per-frame failures");
    for (const auto& j : out["stages"])
      std::printf("%-18s %10.1f %7.1f%% %s\n", j["stage"].get<std::string>().c_str(), j["seconds"].get<double>(),
                  total > 0 ? 100 * j["seconds"].get<double>() / total : 0.0,
                  j["ok"].get<bool>() ? std::to_string(j["failed_frames"].get<int>()).c_str() : "FAILED");
    std::printf("%-18s %10.1f   (%d frames, %d threads)\n", "total", total, range.size(), ctx.threads);
  }
  return exitCode;
}

}  // namespace

CommandRunner addRunCommand(CLI::App& app) {
  auto a = std::make_shared<RunArgs>();
  auto* cmd = app.add_subcommand("run", "Run pipeline stages on a sequence or a frame range of it");
  cmd->add_option("SEQ", a->sequence, "sequence folder")->required();
  cmd->add_option("--stages", a->stages, "all, or a comma-separated list: segment, object-init, object-track, ...");
  cmd->add_option("--frames", a->frames, "half-open frame range A:B (e.g. 120:181)");
  cmd->add_option("--threads", a->threads, "worker threads; results do not depend on it");
  cmd->add_flag("--redetect", a->redetect, "re-run detectors even where imported results exist");
  cmd->add_option("--mano-dir", a->manoDir, "folder holding MANO_RIGHT.pkl and MANO_LEFT.pkl");
  cmd->add_option("--workspace", a->workspace, "write everything that would go under SEQ/ here instead");
  cmd->add_flag("--overwrite", a->overwrite, "let the labels stage replace existing annotations (old ones go to backup)");
  cmd->add_option("--hand-window", a->handWindow,
                  "hand-fit: after the keypoint pass, fit each frame again tied to the mean pose of +-N frames (off by default: "
                  "the triangulated joints are already spline-smoothed)")
      ->check(CLI::Range(0, 30));
  cmd->add_option("--masks", a->masks, "masks the stages after segment read: auto (sam2/ if it exists, else studio/), sam2 or studio")
      ->check(CLI::IsMember({"auto", "sam2", "studio"}));
  cmd->add_option("--worker", a->workers,
                  "KIND=COMMAND: a lab's own segmenter, pose_estimator or hand_landmarker speaking the external-worker "
                  "protocol (README.md) does that stage's job; repeatable");
  cmd->add_option("--worker-timeout", a->workerTimeout, "seconds a worker may take per request before it is killed and restarted")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--param", a->params,
                  "STAGE.KEY=VALUE: a stage parameter other than its default (e.g. object-track.smoothness=0.01); repeatable; "
                  "run.json records the values used");
  cmd->add_flag("--json", a->json, "print one JSON document on stdout");
  return [a] { return runRun(*a); };
}

}  // namespace hocap::cli
