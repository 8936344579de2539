#pragma once
// Running an outside program (sbatch, squeue, scancel) and reading what it says. The program
// is started directly with its arguments (posix_spawnp), never through a shell: a recording's
// folder name or a job id can hold any character and is still one argument.
#include <functional>
#include <string>
#include <vector>

namespace hocap::pipeline {

struct CommandResult {
  int exit_code = -1;  // -1: ended by a signal; 127: could not be started (said in `out`)
  std::string out;     // its stdout and stderr, interleaved as written
};

// The seam a caller may replace (the tests use a real Slurm, or a runner that has none).
using CommandRunnerFn = std::function<CommandResult(const std::vector<std::string>&)>;

// argv[0] is looked up on PATH. Waits for the program to end.
CommandResult runCommand(const std::vector<std::string>& argv);

}  // namespace hocap::pipeline
