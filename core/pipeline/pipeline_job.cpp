#include "pipeline/pipeline_job.h"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <nlohmann/json.hpp>

#include "io/utc_time.h"
#include "io/yaml_fields.h"
#include "pipeline/stage_table.h"

namespace hocap::pipeline {
namespace {

std::string wallClock() { return io::localText(std::chrono::system_clock::now(), "%H:%M:%S"); }

std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f s", s);
  return buf;
}

// The first few per-frame failures of a finished run, from its run.json: the count alone does
// not tell a reviewer whether it is one missing view or a whole object lost.
std::vector<std::string> firstFailures(const std::filesystem::path& runJson, std::size_t count) {
  std::vector<std::string> lines;
  try {
    if (!std::filesystem::exists(runJson)) return lines;
    const auto j = io::loadJsonFile(runJson);  // bounded: size, nesting, numbers
    for (const auto& f : j.value("failures", nlohmann::json::array())) {
      if (lines.size() == count) break;
      const int frame = f.value("frame", -1);
      const std::string track = f.value("track", "");
      lines.push_back((frame >= 0 ? "frame " + std::to_string(frame) : std::string("all frames")) + (track.empty() ? "" : " " + track) +
                      ": " + f.value("reason", ""));
    }
  } catch (const std::exception&) {
  }
  return lines;
}

}  // namespace

std::string stateName(StageState state) {
  switch (state) {
    case StageState::Waiting: return "waiting";
    case StageState::Running: return "running";
    case StageState::Done: return "done";
    case StageState::Failed: return "failed";
    case StageState::Cancelled: return "cancelled";
    case StageState::Skipped: return "skipped";
  }
  return "?";
}

PipelineJob::PipelineJob(const std::vector<std::string>& stages, StageContext context, Callbacks callbacks)
    : context_(std::move(context)), callbacks_(std::move(callbacks)) {
  for (const auto& name : stages) {
    Slot s;
    s.name = name;
    s.stage = makeStage(name);
    s.status.stage = name;
    slots_.push_back(std::move(s));
  }
}

std::unique_ptr<PipelineJob> PipelineJob::ofStages(std::vector<std::unique_ptr<Stage>> stages, StageContext context, Callbacks callbacks) {
  return std::unique_ptr<PipelineJob>(new PipelineJob(std::move(stages), std::move(context), std::move(callbacks), nullptr));
}

PipelineJob::PipelineJob(std::vector<std::unique_ptr<Stage>> stages, StageContext context, Callbacks callbacks, std::nullptr_t)
    : context_(std::move(context)), callbacks_(std::move(callbacks)) {
  for (auto& stage : stages) {
    Slot s;
    s.name = stage ? stage->name() : std::string("?");
    s.stage = std::move(stage);
    s.status.stage = s.name;
    slots_.push_back(std::move(s));
  }
}

PipelineJob::~PipelineJob() {
  cancel();
  if (thread_.joinable()) thread_.join();
}

void PipelineJob::start() {
  if (started_.exchange(true)) return;
  context_.cancel = &cancel_;
  thread_ = std::thread([this] { run(); });
}

void PipelineJob::cancel() {
  if (cancel_.exchange(true) || !started_ || finished_) return;
  log("cancel requested");
}

bool PipelineJob::wait(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  return ended_.wait_for(lock, timeout, [this] { return finished_.load(); });
}

void PipelineJob::wait() {
  std::unique_lock lock(mutex_);
  ended_.wait(lock, [this] { return finished_.load(); });
}

void PipelineJob::log(const std::string& text) {
  JobLogLine line{wallClock(), text};
  {
    std::lock_guard lock(mutex_);
    log_.push_back(line);
  }
  if (callbacks_.logged) callbacks_.logged(line);
}

void PipelineJob::setState(std::size_t i, StageState state) {
  StageStatus copy;
  {
    std::lock_guard lock(mutex_);
    slots_[i].status.state = state;
    copy = statusAt(i, Clock::now());
  }
  if (callbacks_.stageChanged) callbacks_.stageChanged(copy);
}

void PipelineJob::run() {
  {
    std::string names;
    for (const auto& s : slots_) names += (names.empty() ? "" : ", ") + s.name;
    log("run of " + names + " on frames " + std::to_string(context_.frames.begin) + ":" + std::to_string(context_.frames.end) + ", " +
        std::to_string(context_.threads) + " threads");
  }
  bool ok = true;
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    // Later stages read the earlier ones' results: after a failure or a cancel they would only
    // fail too, or worse, run on stale inputs.
    if (!ok || cancel_) {
      setState(i, StageState::Skipped);
      continue;
    }
    runOne(i);
    std::lock_guard lock(mutex_);
    ok = slots_[i].status.state == StageState::Done;
  }
  const bool cancelled = cancel_.load();
  log(ok ? "run finished" : cancelled ? "run cancelled" : "run stopped after a failure");
  // Before wait() returns, so a waiter sees whatever the callback did.
  if (callbacks_.finished) callbacks_.finished(ok, cancelled);
  {
    std::lock_guard lock(mutex_);
    ok_ = ok;
    finished_ = true;
  }
  ended_.notify_all();
}

void PipelineJob::runOne(std::size_t i) {
  Slot& slot = slots_[i];
  {
    std::lock_guard lock(mutex_);
    slot.start = Clock::now();
  }
  setState(i, StageState::Running);
  log(slot.name + ": started");
  StageRun result;
  if (!slot.stage) {
    result.stage = slot.name;
    result.error = "unknown stage '" + slot.name + "' or not available in this version";
  } else {
    StageContext ctx = context_;
    ctx.progress = [this, i](int done, int total, const std::string& what) { onProgress(i, done, total, what); };
    result = runStage(*slot.stage, ctx);
  }
  const bool cancelled = !result.ok && cancel_;
  StageState state = result.ok ? StageState::Done : cancelled ? StageState::Cancelled : StageState::Failed;
  {
    std::lock_guard lock(mutex_);
    slot.end = Clock::now();
    slot.status.result = result;
    if (result.ok && slot.status.total > 0) slot.status.done = slot.status.total;
  }
  setState(i, state);
  if (result.ok) {
    log(slot.name + ": done in " + seconds(result.seconds) + ", " + std::to_string(result.failed_frames) + " per-frame failure" +
        (result.failed_frames == 1 ? "" : "s"));
    for (const auto& f : firstFailures(result.run_json, 3)) log(slot.name + ":   " + f);
    if (!result.backup.empty()) log(slot.name + ": previous results moved to " + result.backup.string());
  } else if (cancelled) {
    log(slot.name + ": cancelled after " + seconds(result.seconds) + "; nothing written, earlier results kept");
  } else {
    log(slot.name + ": FAILED after " + seconds(result.seconds) + ": " + result.error);
  }
}

void PipelineJob::onProgress(std::size_t i, int done, int total, const std::string& what) {
  // Stages may report from several threads at once: the mutex orders them, and a late report
  // of a smaller count does not move the bar back.
  bool newWhat = false;
  {
    std::lock_guard lock(mutex_);
    Slot& slot = slots_[i];
    auto& st = slot.status;
    if (!slot.firstReport) {
      slot.firstReport = Clock::now();
      slot.firstDone = done;
    }
    if (total != st.total) {
      // A stage that changes its total (passes of different length) restarts the rate.
      slot.firstReport = Clock::now();
      slot.firstDone = done;
    }
    if (total != st.total || done > st.done) st.done = done;
    st.total = total;
    newWhat = what != st.what;
    st.what = what;
  }
  if (newWhat) log(slots_[i].name + ": " + what);
  if (callbacks_.progress) callbacks_.progress(slots_[i].name, done, total, what);
}

StageStatus PipelineJob::statusAt(std::size_t i, Clock::time_point now) const {
  const Slot& slot = slots_[i];
  StageStatus st = slot.status;
  if (st.state == StageState::Running) {
    st.elapsed_s = std::chrono::duration<double>(now - slot.start).count();
    if (slot.firstReport && st.done > slot.firstDone && st.total > 0) {
      const double since = std::chrono::duration<double>(now - *slot.firstReport).count();
      const double perStep = since / (st.done - slot.firstDone);
      st.remaining_s = std::max(0, st.total - st.done) * perStep;
    }
  } else if (st.state == StageState::Done || st.state == StageState::Failed || st.state == StageState::Cancelled) {
    st.elapsed_s = std::chrono::duration<double>(slot.end - slot.start).count();
    if (st.state == StageState::Done) st.remaining_s = 0.0;
  }
  return st;
}

JobSnapshot PipelineJob::snapshot() const {
  JobSnapshot snap;
  const auto now = Clock::now();
  std::lock_guard lock(mutex_);
  for (std::size_t i = 0; i < slots_.size(); ++i) snap.stages.push_back(statusAt(i, now));
  snap.log = log_;
  snap.started = started_;
  snap.finished = finished_;
  snap.ok = ok_;
  snap.cancelled = cancel_;
  return snap;
}

std::vector<std::string> stagesFrom(const std::string& name) {
  std::vector<std::string> out;
  bool on = false;
  for (const auto& s : stageTable()) {
    on |= s.name == name;
    if (!on) continue;
    if (!s.in_all && s.name != name) continue;  // calibrated on request only, as with "all"
    if (s.make) out.emplace_back(s.name);
  }
  return out;
}

}  // namespace hocap::pipeline
