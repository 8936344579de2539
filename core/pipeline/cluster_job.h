#pragma once
// A recording's automatic stages handed to Slurm (hocap submit / hocap jobs): the plan (stage
// groups, chunks, attempts) in <seq>/processed/jobs/<job>/plan.json, one sbatch script per
// group, and the bookkeeping that makes it survive failures. Each group is a job (an array of
// chunks, or one task for a whole-sequence stage) followed by a "finish" job that Slurm starts
// when the group's tasks have all ended (afterany): it resubmits the chunks that did not finish,
// up to the retry limit, merges the finished ones into the recording and submits the next group.
// A chunk counts as finished only by its status file, written after its run succeeded, so a
// chunk cancelled or lost with its node is simply not finished; nothing finished is redone.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <iosfwd>
#include <string>
#include <vector>

#include "io/sequence.h"
#include "pipeline/command_runner.h"
#include "pipeline/job_plan.h"

namespace hocap::pipeline {

struct SubmitOptions {
  std::vector<std::string> stages;  // pipeline order
  int chunk_frames = 500;
  int overlap = 8;
  int retries = 2;          // resubmissions of a failed chunk
  int threads = 1;          // per task (--cpus-per-task)
  std::string partition;    // empty: the cluster's default
  std::filesystem::path hocap;  // the hocap binary the tasks run
  std::vector<std::string> run_args;  // passed on to each `hocap run` (--param, --mano-dir, ...)
  bool dry_run = false;     // the plan and scripts only; `hocap jobs` does not take it for the newest job
};

class ClusterJob {
 public:
  // A new job: the plan and the scripts written under <seq>/processed/jobs/<name>/.
  static ClusterJob create(const io::Sequence& seq, const SubmitOptions& options, const std::string& name);
  // An existing job (the newest when `name` is empty). Throws io::FormatError naming the plan.
  static ClusterJob open(const std::filesystem::path& sequenceFolder, const std::string& name = {});

  const std::filesystem::path& folder() const { return folder_; }
  const JobPlan& plan() const { return plan_; }
  const std::string& name() const { return plan_.job; }
  int groups() const { return static_cast<int>(plan_.groups.size()); }

  // The sbatch script of a group (an array script for a chunked one) and of its finish job.
  std::filesystem::path groupScript(int group) const;
  std::filesystem::path finishScript(int group) const;

  // Submits the first group and its finish job; returns their Slurm ids.
  std::vector<std::string> submit(const CommandRunnerFn& run);

  // Whether chunk (or the single task) `task` of `group` finished, by its status file.
  bool finished(int group, int task) const;
  int tasks(int group) const { return plan_.tasks(group); }
  // The finish job's work; returns 0 when the job goes on or is done, 1 when chunks failed past
  // the retry limit (their frames are merged as missing and reported).
  int finishGroup(int group, const CommandRunnerFn& run, std::string& summary);

  // The state for `hocap jobs`: per group and task, finished / queued (squeue) / failed.
  nlohmann::json status(const CommandRunnerFn& run) const;

 private:
  ClusterJob(std::filesystem::path folder, JobPlan plan) : folder_(std::move(folder)), plan_(std::move(plan)) {}
  void save() const;
  // Group `group` (only `tasks` of it when given) and its finish job; with `afterJob` (the finish
  // job that submits it) the group waits for that job to end well (afterok).
  std::vector<std::string> submitGroup(int group, const std::vector<int>& tasks, const CommandRunnerFn& run, const std::string& afterJob);
  // Merges a chunked group's finished chunks into the recording; false (said in the plan and
  // `summary`) when the merge failed.
  bool mergeGroup(int group, std::ostringstream& out, std::string& summary);
  std::filesystem::path groupFolder(int group) const;
  std::filesystem::path statusFile(int group, int task) const;
  std::filesystem::path workspace(int group, int task) const;
  std::filesystem::path recording() const;  // the one this job folder lies in

  std::filesystem::path folder_;
  JobPlan plan_;
};

}  // namespace hocap::pipeline
