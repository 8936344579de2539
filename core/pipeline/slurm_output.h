#pragma once
// Reading what Slurm's commands print: the job id of `sbatch --parsable` and the array tasks
// of `squeue -r -o "%i %T"`. Slurm prints these for people first, so sites differ in what
// surrounds them (job_submit plugins' messages, compressed task lists).
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace hocap::pipeline {

// "3", "0-3", "0-3%2", "[2-3,5]" as Slurm prints array tasks: the task numbers.
std::vector<int> expandArrayTasks(std::string text);

// `sbatch --parsable` prints "<id>" or "<id>;<cluster>" on a line of its own; a site's
// messages may come before it. The last such line's id.
std::optional<std::string> parsableJobId(const std::string& out);

// squeue's "<job>[_<tasks>] <STATE>" lines: state per task per job, for the jobs in `jobs`
// only. A job without a task part is task 0.
std::map<std::string, std::map<int, std::string>> queuedTasks(const std::string& squeueOut, const std::set<std::string>& jobs);

}  // namespace hocap::pipeline
