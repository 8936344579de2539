#include "pipeline/run_request.h"

#include <sstream>
#include <stdexcept>
#include <thread>

#include "detect/worker_protocol.h"
#include "pipeline/constraints.h"
#include "pipeline/runner.h"
#include "pipeline/stage_params.h"

namespace hocap::pipeline {
namespace fs = std::filesystem;

detect::WorkerConfig parseWorkerOption(const std::string& text, double timeoutS) {
  const auto eq = text.find('=');
  const auto kind = eq == std::string::npos ? std::nullopt : detect::parseKind(text.substr(0, eq));
  if (!kind) throw std::invalid_argument("--worker " + text + ": expected KIND=COMMAND with KIND segmenter, pose_estimator or hand_landmarker");
  detect::WorkerConfig c;
  c.kind = *kind;
  std::istringstream words(text.substr(eq + 1));
  for (std::string w; words >> w;) c.command.push_back(w);
  if (c.command.empty()) throw std::invalid_argument("--worker " + text + ": no command");
  if (!(timeoutS > 0)) throw std::invalid_argument("--worker-timeout must be above 0 seconds");
  c.request_timeout = std::chrono::milliseconds(static_cast<long long>(timeoutS * 1000));
  return c;
}

std::vector<std::string> RunRequest::runOptions() const {
  std::vector<std::string> out;
  if (!workspace.empty()) out.insert(out.end(), {"--workspace", fs::absolute(workspace).string()});
  for (const auto& [stage, keys] : params.items())
    for (const auto& [key, value] : keys.items()) out.insert(out.end(), {"--param", stage + "." + key + "=" + (value.is_string() ? value.get<std::string>() : value.dump())});
  for (const auto& w : workers) out.insert(out.end(), {"--worker", w});
  if (!workers.empty()) {
    std::ostringstream t;
    t << worker_timeout_s;
    out.insert(out.end(), {"--worker-timeout", t.str()});
  }
  if (!registry.empty()) out.insert(out.end(), {"--registry", fs::absolute(registry).string()});
  if (masks != "auto") out.insert(out.end(), {"--masks", masks});
  if (redetect) out.emplace_back("--redetect");
  if (overwrite) out.emplace_back("--overwrite");
  if (hand_window > 0) out.insert(out.end(), {"--hand-window", std::to_string(hand_window)});
  if (!mano_dir.empty()) out.insert(out.end(), {"--mano-dir", fs::absolute(mano_dir).string()});
  return out;
}

StageContext makeContext(const io::Sequence& seq, const RunRequest& r) {
  StageContext ctx;
  ctx.sequence = &seq;
  ctx.root = r.workspace.empty() ? seq.folder : r.workspace;
  ctx.frames = r.frames.empty() ? FrameRange::all(seq.numFrames()) : parseFrameRange(r.frames, seq.numFrames());
  if (r.threads < 0) throw std::invalid_argument("--threads must not be negative");
  ctx.threads = r.threads > 0 ? r.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  ctx.redetect = r.redetect;
  ctx.overwrite = r.overwrite;
  if (r.hand_window < 0 || r.hand_window > 30) throw std::invalid_argument("--hand-window must be from 0 to 30");
  ctx.hand_window = r.hand_window;
  ctx.mano_dir = r.mano_dir;
  ctx.cache_dir = r.cache_dir.empty() ? defaultCacheDir() : r.cache_dir;
  ctx.registry = r.registry;
  if (r.masks != "auto" && r.masks != "sam2" && r.masks != "studio")
    throw std::invalid_argument("--masks " + r.masks + ": expected auto, sam2 or studio");
  ctx.mask_source = r.masks == "auto" ? "" : r.masks;
  validateParams(r.params);
  ctx.params = r.params;
  // A malformed constraints file is bad input: said before any stage runs, not as a stage failure.
  readConstraints(ctx.input(kConstraintsFile), seq.numFrames());
  for (const auto& text : r.workers) {
    auto c = parseWorkerOption(text, r.worker_timeout_s);
    try {
      detect::ExternalWorker check(c);  // the command exists and is executable
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--worker: ") + e.what());
    }
    c.stderr_log = ctx.processed() / "workers" / (detect::kindName(c.kind) + ".log");
    fs::create_directories(c.stderr_log.parent_path());
    ctx.workers.push_back(std::move(c));
  }
  return ctx;
}

PreparedRun prepareRun(const io::Sequence& seq, const RunRequest& r) {
  PreparedRun run;
  run.stages = stagesFor(seq, r.stages, &run.note);
  run.context = makeContext(seq, r);
  return run;
}

}  // namespace hocap::pipeline
