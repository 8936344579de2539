#pragma once
// A cluster job's plan (<seq>/processed/jobs/<job>/plan.json) as typed data: what hocap submit
// decided (chunks, stage groups, the run's arguments) and what has happened since (each
// group's state and attempts, each Slurm submission). The file lies in the recording, where
// anyone may edit it, so reading checks every key the job uses, of the type it uses it as,
// and names the file and the key when one is wrong.
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/chunk_plan.h"

namespace hocap::pipeline {

// One group of stages as it runs: waiting, queued, done, failed.
struct GroupPlan {
  std::vector<std::string> stages;
  bool chunked = false;
  std::string state = "waiting";
  std::map<int, int> attempts;  // task -> failed runs so far
  std::optional<std::string> summary;
  std::optional<int> merged_files;                    // a chunked group's merge
  std::optional<std::vector<FrameRange>> missing_frames;
};

// One sbatch of a group's array (all its tasks, or the retried ones) and of its finish job.
struct SlurmSubmission {
  int group = 0;
  std::vector<int> tasks;
  std::string array_job, finish_job;
  std::string submitted;  // UTC stamp
};

struct JobPlan {
  std::string job;       // the job folder's name
  std::string sequence;  // the recording, absolute
  int num_frames = 0;
  std::string created;
  std::string hocap;     // the binary the tasks run
  int chunk_frames = 0, overlap = 0, retries = 0, threads = 1;
  std::string partition;
  std::vector<std::string> run_args;
  std::string state;     // submitted, dry-run, done, failed, merge failed
  std::optional<std::string> finished;
  std::vector<Chunk> chunks;
  std::vector<GroupPlan> groups;
  std::vector<SlurmSubmission> slurm;

  int tasks(int group) const;  // chunks of a chunked group, else 1
};

nlohmann::json toJson(const JobPlan& plan);
// `folderName`: the job folder's own name, which `job` must equal (it makes paths).
// Throws io::FormatError naming `file` and the key.
JobPlan jobPlanFromJson(const nlohmann::json& j, const std::string& folderName, const std::filesystem::path& file);

}  // namespace hocap::pipeline
