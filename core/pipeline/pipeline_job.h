#pragma once
// A list of stages run one after another on a thread of its own, so a GUI can start a run,
// watch it (snapshot() or callbacks) and cancel it without ever waiting on a stage. The stages
// are the same objects `hocap run` runs, through the same runStage, so a cancelled or failed
// stage commits nothing and the results of the stages before it stay.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "pipeline/runner.h"
#include "pipeline/stage.h"

namespace hocap::pipeline {

enum class StageState { Waiting, Running, Done, Failed, Cancelled, Skipped };
std::string stateName(StageState state);  // "waiting", "running", ...

struct StageStatus {
  std::string stage;
  StageState state = StageState::Waiting;
  int done = 0, total = 0;  // the stage's last progress report
  std::string what;         // what it said it was doing
  double elapsed_s = 0;     // running: so far; finished: the whole stage
  std::optional<double> remaining_s;  // running, once the stage has reported some progress
  StageRun result;          // once finished (Done, Failed or Cancelled)
};

struct JobLogLine {
  std::string time;  // local wall-clock "HH:MM:SS"
  std::string text;  // "object-track: done in 3.2 s, 0 per-frame failures"
};

struct JobSnapshot {
  std::vector<StageStatus> stages;
  std::vector<JobLogLine> log;  // every line since the start (a run's log is a few dozen lines)
  bool started = false, finished = false;
  bool ok = false;         // finished and every stage done
  bool cancelled = false;  // cancel() was called
};

class PipelineJob {
 public:
  // Called on the job's thread (a GUI polls snapshot() instead, or re-posts to its own thread).
  struct Callbacks {
    std::function<void(const StageStatus&)> stageChanged;  // state changes, not every progress step
    std::function<void(const JobLogLine&)> logged;
    std::function<void(bool ok, bool cancelled)> finished;  // before wait() returns
    // Every progress report of a stage (from the stage's threads): a terminal's progress line.
    std::function<void(const std::string& stage, int done, int total, const std::string& what)> progress;
  };

  // Stages by name (makeStage); an unknown name fails when its turn comes. The context's
  // progress and cancel are the job's own; everything else (frames, params, threads) is used as
  // given.
  PipelineJob(const std::vector<std::string>& stages, StageContext context, Callbacks callbacks = {});
  // Stage objects made elsewhere (tests, plug-ins). A factory, not a constructor: a braced list
  // of names would otherwise also match vector<unique_ptr>'s iterator-pair constructor.
  static std::unique_ptr<PipelineJob> ofStages(std::vector<std::unique_ptr<Stage>> stages, StageContext context, Callbacks callbacks = {});
  ~PipelineJob();  // cancels and joins
  PipelineJob(const PipelineJob&) = delete;
  PipelineJob& operator=(const PipelineJob&) = delete;

  void start();   // once; the run begins on the job's thread
  void cancel();  // returns at once; the running stage stops at its next frame
  // Waits for the end of the run; false when `timeout` passed first.
  bool wait(std::chrono::milliseconds timeout);
  void wait();

  JobSnapshot snapshot() const;  // thread-safe copy
  bool finished() const { return finished_.load(); }
  const StageContext& context() const { return context_; }

 private:
  PipelineJob(std::vector<std::unique_ptr<Stage>> stages, StageContext context, Callbacks callbacks, std::nullptr_t);
  using Clock = std::chrono::steady_clock;
  void run();
  void runOne(std::size_t i);
  void onProgress(std::size_t i, int done, int total, const std::string& what);
  void log(const std::string& text);  // takes mutex_ itself
  void setState(std::size_t i, StageState state);
  StageStatus statusAt(std::size_t i, Clock::time_point now) const;  // mutex_ held

  struct Slot {
    std::string name;
    std::unique_ptr<Stage> stage;  // nullptr: unknown name
    StageStatus status;
    Clock::time_point start, end;
    // The rate comes from the first progress report on, so setup (baking SDF grids, loading
    // models) does not make the rest look slower than it is.
    std::optional<Clock::time_point> firstReport;
    int firstDone = 0;
  };

  StageContext context_;
  Callbacks callbacks_;
  std::vector<Slot> slots_;
  std::vector<JobLogLine> log_;
  mutable std::mutex mutex_;
  std::condition_variable ended_;
  std::atomic<bool> cancel_{false};
  std::atomic<bool> started_{false};
  std::atomic<bool> finished_{false};
  bool ok_ = false;
  std::thread thread_;
};

// `name` and every stage after it in stageOrder() that is built in this version, leaving out
// hand-calibrate as "all" does unless it is `name` itself; empty for an unknown name.
std::vector<std::string> stagesFrom(const std::string& name);

}  // namespace hocap::pipeline
