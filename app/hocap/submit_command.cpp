// `hocap submit SEQ... --stages LIST [--chunk-frames N] [--overlap K] [--retries R] [--threads T]
// [--partition P] [--param STAGE.KEY=VALUE]... [--dry-run] [--json]` hands the automatic stages to
// Slurm; `hocap jobs SEQ [--job NAME] [--wait SECONDS] [--json]` shows where they are (and
// `--finish G` is what the finish jobs run: retry, merge, go on). See pipeline/cluster_job.h.
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iostream>
#include <thread>

#include "commands.h"
#include "run_options.h"
#include "io/format_error.h"
#include "io/utc_time.h"
#include "pipeline/cluster_job.h"
#include "pipeline/runner.h"

namespace hocap::cli {
namespace fs = std::filesystem;
namespace {

struct SubmitArgs {
  std::vector<std::string> sequences;
  std::string stages;
  pipeline::SubmitOptions options;
  pipeline::RunRequest request;     // what each job's `hocap run` is asked
  std::vector<std::string> params;  // STAGE.KEY=VALUE
  bool dryRun = false;
  bool json = false;
};

struct JobsArgs {
  std::string sequence, job;
  int finish = -1;
  double wait = 0;
  bool json = false;
};

fs::path selfExe() {
  std::error_code ec;
  const auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path("hocap") : p;
}

int submit(SubmitArgs a) {
  auto o = a.options;
  o.hocap = selfExe();
  try {
    o.stages = pipeline::parseStageList(a.stages);
  } catch (const std::exception& e) {
    std::cerr << "hocap submit: --stages " << a.stages << ": " << e.what() << "\n";
    return 2;
  }
  try {
    applyParams(a.params, a.request);
  } catch (const std::invalid_argument& e) {
    std::cerr << "hocap submit: " << e.what() << "\n";
    return 2;
  }
  o.run_args = a.request.runOptions();
  // Every recording checked before anything is submitted.
  std::vector<io::Sequence> seqs;
  for (const auto& s : a.sequences) {
    auto load = io::loadSequence(s);
    if (!load.sequence) {
      std::cerr << "hocap submit: " << s << ": " << (load.problems.empty() ? "not a recording" : load.problems.front().message) << "\n";
      return 2;
    }
    // The request checked as each job's `hocap run` will check it, before anything is submitted.
    try {
      (void)pipeline::makeContext(*load.sequence, a.request);
    } catch (const std::exception& e) {
      std::cerr << "hocap submit: " << s << ": " << e.what() << "\n";
      return 2;
    }
    seqs.push_back(std::move(*load.sequence));
  }
  nlohmann::json out = nlohmann::json::array();
  const std::string name = io::utcStamp(std::chrono::system_clock::now(), io::StampStyle::Compact);
  o.dry_run = a.dryRun;
  // Every plan written before anything is submitted: a recording that cannot take one stops all.
  std::vector<pipeline::ClusterJob> made;
  for (const auto& seq : seqs) {
    auto mine = o;
    std::string note;
    mine.stages = pipeline::stagesFor(seq, a.stages, &note);  // as hocap run takes them
    if (!note.empty()) std::cerr << "hocap submit: " << note << "\n";
    try {
      made.push_back(pipeline::ClusterJob::create(seq, mine, name));
    } catch (const io::FormatError& e) {
      std::cerr << "hocap submit: " << e.what() << "\n";
      return 2;
    } catch (const std::invalid_argument& e) {
      std::cerr << "hocap submit: " << e.what() << "\n";
      return 2;
    }
  }
  for (auto& job : made) {
    const std::string folder = job.plan().sequence;
    nlohmann::json j{{"sequence", folder}, {"job", job.name()}, {"folder", job.folder().string()}, {"chunks", job.plan().chunks.size()},
                     {"groups", pipeline::toJson(job.plan())["groups"]}};
    if (a.dryRun) {
      j["scripts"] = nlohmann::json::array();
      for (int g = 0; g < job.groups(); ++g) j["scripts"].push_back({job.groupScript(g).string(), job.finishScript(g).string()});
      if (!a.json)
        for (int g = 0; g < job.groups(); ++g) {
          std::cout << "# " << job.groupScript(g).string() << "\n" << std::ifstream(job.groupScript(g)).rdbuf() << "\n";
          std::cout << "# " << job.finishScript(g).string() << "\n" << std::ifstream(job.finishScript(g)).rdbuf() << "\n";
        }
    } else {
      try {
        const auto ids = job.submit(pipeline::runCommand);
        j["slurm"] = ids;
        if (!a.json)
          std::cout << folder << ": job " << job.name() << ", " << job.plan().chunks.size() << " chunks, Slurm jobs " << ids[0] << " (then " << ids[1]
                    << "); hocap jobs " << folder << " shows it\n";
      } catch (const std::exception& e) {
        std::cerr << "hocap submit: " << folder << ": " << e.what() << "\n";
        return 1;
      }
    }
    out.push_back(j);
  }
  if (a.json) std::cout << nlohmann::json{{"jobs", out}, {"dry_run", a.dryRun}}.dump(2) << "\n";
  return 0;
}

void printStatus(const nlohmann::json& s) {
  std::cout << s["sequence"].get<std::string>() << ": job " << s["job"].get<std::string>() << ", " << s["state"].get<std::string>() << "\n";
  for (std::size_t g = 0; g < s["groups"].size(); ++g) {
    const auto& gj = s["groups"][g];
    std::cout << "  group " << g << " ";
    for (const auto& st : gj["stages"]) std::cout << st.get<std::string>() << " ";
    std::cout << "(" << gj["state"].get<std::string>() << ")\n";
    for (const auto& t : gj["tasks"]) {
      std::cout << "    task " << t["task"].get<int>();
      if (t.contains("frames")) std::cout << " frames " << t["frames"][0].get<int>() << ":" << t["frames"][1].get<int>();
      std::cout << "  " << t["state"].get<std::string>() << ", attempt " << t["attempts"].get<int>() << "\n";
    }
    if (gj.contains("summary")) std::cout << "    " << gj["summary"].get<std::string>() << "\n";
  }
}

int jobs(const JobsArgs& a) {
  try {
    auto job = pipeline::ClusterJob::open(a.sequence, a.job);
    if (a.finish >= 0) {
      if (a.finish >= job.groups()) {
        std::cerr << "hocap jobs: --finish " << a.finish << ": the job has " << job.groups() << " groups\n";
        return 2;
      }
      std::string summary;
      const int rc = job.finishGroup(a.finish, pipeline::runCommand, summary);
      std::cout << summary << "\n";
      return rc;
    }
    if (job.plan().state == "dry-run") std::cerr << "hocap jobs: " << job.name() << " was written by --dry-run and never submitted\n";
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<long long>(a.wait * 1000));
    while (a.wait > 0 && std::chrono::steady_clock::now() < until) {
      const std::string state = pipeline::ClusterJob::open(a.sequence, job.name()).plan().state;
      if (state == "done" || state == "failed" || state == "merge failed" || state == "dry-run") break;
      std::this_thread::sleep_for(std::chrono::seconds(1));
    }
    job = pipeline::ClusterJob::open(a.sequence, job.name());
    const auto s = job.status(pipeline::runCommand);
    if (a.json) std::cout << s.dump(2) << "\n";
    else printStatus(s);
    if (a.wait > 0) return s["state"] == "done" ? 0 : 1;
    return 0;
  } catch (const io::FormatError& e) {
    std::cerr << "hocap jobs: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "hocap jobs: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace

CommandRunner addSubmitCommand(CLI::App& app) {
  auto a = std::make_shared<SubmitArgs>();
  auto* cmd = app.add_subcommand("submit", "Run the automatic stages on a Slurm cluster: frame chunks as job arrays, retried and merged");
  cmd->add_option("SEQ", a->sequences, "recording folders")->required();
  cmd->add_option("--stages", a->stages, "stages, comma-separated, or all")->required();
  cmd->add_option("--chunk-frames", a->options.chunk_frames, "frames per chunk (default 500)")->check(CLI::PositiveNumber);
  cmd->add_option("--overlap", a->options.overlap, "frames each chunk also computes on each side, for warm starts and smoothness (default 8)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--retries", a->options.retries, "times a failed chunk is resubmitted (default 2)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", a->options.threads, "threads (and Slurm CPUs) per task (default 1)")->check(CLI::PositiveNumber);
  cmd->add_option("--partition", a->options.partition, "the Slurm partition (default: the cluster's)");
  addRunRequestOptions(cmd, a->request, a->params);  // as hocap run takes them
  cmd->add_flag("--dry-run", a->dryRun, "write the plan and the sbatch scripts and print them; submit nothing");
  cmd->add_flag("--json", a->json, "print one JSON document on stdout");
  return [a] { return submit(*a); };
}

CommandRunner addJobsCommand(CLI::App& app) {
  auto a = std::make_shared<JobsArgs>();
  auto* cmd = app.add_subcommand("jobs", "Where a recording's Slurm job is: each chunk finished, queued, running or failed");
  cmd->add_option("SEQ", a->sequence, "the recording folder")->required();
  cmd->add_option("--job", a->job, "the job (default: the newest)");
  cmd->add_option("--wait", a->wait, "wait up to SECONDS for the job to end; exit 0 if it is done");
  cmd->add_option("--finish", a->finish, "what a finish job runs after group G: retry failed chunks, or merge and submit the next group");
  cmd->add_flag("--json", a->json, "print one JSON document on stdout");
  return [a] { return jobs(*a); };
}

}  // namespace hocap::cli
