// `hocap run SEQ [--stages LIST|all] [--frames A:B] ...`: the pipeline's stages on a sequence
// or a frame range of it, the same Stage objects the GUI runs.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "commands.h"
#include "run_options.h"
#include "io/format_error.h"
#include "io/sequence.h"
#include "pipeline/pipeline_job.h"
#include "pipeline/run_request.h"

namespace hocap::cli {
namespace {

struct RunArgs {
  std::string sequence;
  pipeline::RunRequest request;
  std::vector<std::string> params;  // STAGE.KEY=VALUE
  bool json = false;
};

int runRun(RunArgs a) {
  const auto load = io::loadSequence(a.sequence);
  if (!load.sequence) {
    for (const auto& p : load.problems) std::cerr << "hocap run: " << p.file << ": " << p.message << "\n";
    return 2;
  }
  // Other commands carry on past problems (missing frames or views are marked per frame).
  for (const auto& p : load.problems) std::cerr << "warning: " << p.file << ": " << p.message << "\n";
  const auto& seq = *load.sequence;
  pipeline::PreparedRun prepared;
  try {
    applyParams(a.params, a.request);
    prepared = pipeline::prepareRun(seq, a.request);
  } catch (const std::invalid_argument& e) {
    std::cerr << "hocap run: " << e.what() << "\n";
    return 2;
  } catch (const io::FormatError& e) {
    std::cerr << "hocap run: " << e.what() << "\n";
    return 2;
  }
  if (!prepared.note.empty()) std::cerr << "hocap run: " << prepared.note << "\n";
  const auto range = prepared.context.frames;
  const int threads = prepared.context.threads;
  std::mutex printMutex;
  const bool tty = isatty(STDERR_FILENO);
  std::map<std::string, int> lastTenth;
  nlohmann::json out{{"sequence", seq.folder.string()}, {"frames", {range.begin, range.end}}, {"parameters", prepared.context.params},
                     {"stages", nlohmann::json::array()}};
  int exitCode = 0;
  // The job the pipeline panel runs, waited on here: the CLI and the GUI run the same thing.
  pipeline::PipelineJob::Callbacks callbacks;
  callbacks.progress = [&](const std::string& name, int done, int total, const std::string& what) {
    std::lock_guard lock(printMutex);
    if (tty) {
      std::fprintf(stderr, "\r%s: %s %d/%d   ", name.c_str(), what.c_str(), done, total);
      if (done == total) std::fprintf(stderr, "\n");
    } else if (total > 0 && (done * 10 / total != lastTenth.try_emplace(name, -1).first->second)) {
      lastTenth[name] = done * 10 / total;
      std::fprintf(stderr, "%s: %s %d/%d\n", name.c_str(), what.c_str(), done, total);
    }
  };
  callbacks.stageChanged = [&](const pipeline::StageStatus& st) {
    if (st.state != pipeline::StageState::Done && st.state != pipeline::StageState::Failed && st.state != pipeline::StageState::Cancelled) return;
    const auto& r = st.result;
    std::lock_guard lock(printMutex);
    nlohmann::json j{{"stage", r.stage}, {"ok", r.ok}, {"failed_frames", r.failed_frames}, {"seconds", r.seconds}};
    if (!r.ok) j["error"] = r.error;
    else j["run_json"] = r.run_json.string();
    if (!r.backup.empty()) j["backup"] = r.backup.string();
    out["stages"].push_back(j);
    if (!a.json) {
      if (r.ok) std::cout << r.stage << ": done in " << r.seconds << " s, " << r.failed_frames << " per-frame failures (" << r.run_json.string() << ")\n";
      else std::cout << r.stage << ": FAILED: " << r.error << "\n";
    }
    // Later stages need this one's results: the job skips them.
    if (!r.ok && exitCode == 0) exitCode = r.bad_input ? 2 : 1;
  };
  pipeline::PipelineJob job(prepared.stages, std::move(prepared.context), callbacks);
  job.start();
  job.wait();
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
    std::printf("%-18s %10.1f   (%d frames, %d threads)\n", "total", total, range.size(), threads);
  }
  return exitCode;
}

}  // namespace

CommandRunner addRunCommand(CLI::App& app) {
  auto a = std::make_shared<RunArgs>();
  auto* cmd = app.add_subcommand("run", "Run pipeline stages on a sequence or a frame range of it");
  cmd->add_option("SEQ", a->sequence, "sequence folder")->required();
  cmd->add_option("--stages", a->request.stages, "all, or a comma-separated list: segment, object-init, object-track, ...");
  cmd->add_option("--frames", a->request.frames, "half-open frame range A:B (e.g. 120:181)");
  cmd->add_option("--threads", a->request.threads, "worker threads; results do not depend on it");
  cmd->add_option("--workspace", a->request.workspace, "write everything that would go under SEQ/ here instead");
  addRunRequestOptions(cmd, a->request, a->params);
  cmd->add_flag("--json", a->json, "print one JSON document on stdout");
  return [a] { return runRun(*a); };
}

}  // namespace hocap::cli
