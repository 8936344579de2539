#include "pipeline/cluster_job.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include "io/atomic_write.h"
#include "io/file_lock.h"
#include "io/format_error.h"
#include "io/layout_paths.h"
#include "io/utc_time.h"
#include "io/yaml_fields.h"
#include "pipeline/chunk_merge.h"
#include "pipeline/job_scripts.h"
#include "pipeline/slurm_output.h"

namespace hocap::pipeline {
namespace fs = std::filesystem;

namespace {

std::string joined(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

// One writer of a job's plan at a time (a finish job, `hocap jobs --finish`, the submitter):
// waits for the other; never goes unlocked, two writers would lose a chunk's state.
class PlanLock {
 public:
  explicit PlanLock(const fs::path& folder) : lock_(folder / "plan.lock", io::FileLock::Wait::UntilFree, "is held by another writer") {}

 private:
  io::FileLock lock_;
};

void writeScript(const fs::path& file, const std::string& text) {
  io::writeFileAtomic(file, text);
  fs::permissions(file, fs::perms::owner_exec, fs::perm_options::add);
}

}  // namespace

ClusterJob ClusterJob::create(const io::Sequence& seq, const SubmitOptions& o, const std::string& name) {
  const fs::path folder = seq.folder / io::paths::kProcessed / io::paths::kJobsFolder / name;
  // Written into shell scripts: a newline would end a line there.
  if (fs::absolute(seq.folder).string().find('\n') != std::string::npos || o.hocap.string().find('\n') != std::string::npos)
    throw io::FormatError(seq.folder, "a path with a newline cannot go into a job script");
  if (!std::all_of(o.partition.begin(), o.partition.end(), [](unsigned char c) { return std::isalnum(c) || c == '_' || c == '-' || c == '.' || c == ','; }))
    throw std::invalid_argument("--partition " + o.partition + ": not a Slurm partition name");
  fs::create_directories(folder.parent_path());
  if (!fs::create_directory(folder)) throw io::FormatError(folder, "a job of that name exists already");
  JobPlan plan;
  plan.job = name;
  plan.sequence = fs::absolute(seq.folder).lexically_normal().string();
  plan.num_frames = seq.numFrames();
  plan.created = io::utcStamp();
  plan.hocap = o.hocap.string();
  plan.chunk_frames = o.chunk_frames;
  plan.overlap = o.overlap;
  plan.retries = o.retries;
  plan.threads = o.threads;
  plan.partition = o.partition;
  plan.run_args = o.run_args;
  plan.state = o.dry_run ? "dry-run" : "submitted";
  plan.chunks = planChunks(seq.numFrames(), o.chunk_frames, o.overlap);
  for (const auto& g : groupStages(o.stages)) {
    GroupPlan group;
    group.stages = g.stages;
    group.chunked = g.chunked;
    plan.groups.push_back(std::move(group));
  }
  fs::create_directories(folder / "logs");
  if (o.dry_run) io::writeFileAtomic(folder / "dry-run", std::string_view("written by hocap submit --dry-run; never submitted\n"));
  ClusterJob job(folder, std::move(plan));
  for (int g = 0; g < job.groups(); ++g) {
    writeScript(job.groupScript(g), groupScriptText(job.plan_, g, job.groupFolder(g)));
    writeScript(job.finishScript(g), finishScriptText(job.plan_, g));
  }
  job.save();
  return job;
}

ClusterJob ClusterJob::open(const fs::path& sequenceFolder, const std::string& name) {
  const fs::path jobs = sequenceFolder / io::paths::kProcessed / io::paths::kJobsFolder;
  fs::path folder;
  if (!name.empty()) folder = jobs / name;
  else if (fs::exists(jobs))
    for (const auto& e : fs::directory_iterator(jobs))  // names are UTC stamps: the largest is the newest
      if (fs::exists(e.path() / "plan.json") && (folder.empty() || e.path().filename() > folder.filename()) && !fs::exists(e.path() / "dry-run"))
        folder = e.path();
  if (folder.empty() || !fs::exists(folder / "plan.json")) throw io::FormatError(jobs, name.empty() ? "no job was submitted" : "no job named " + name);
  const fs::path file = folder / "plan.json";
  return ClusterJob(folder, jobPlanFromJson(io::loadJsonFile(file), folder.filename().string(), file));
}

void ClusterJob::save() const { io::writeFileAtomic(folder_ / "plan.json", toJson(plan_).dump(1) + "\n"); }
fs::path ClusterJob::groupScript(int g) const { return folder_ / ("group_" + std::to_string(g) + ".sbatch"); }
fs::path ClusterJob::finishScript(int g) const { return folder_ / ("finish_" + std::to_string(g) + ".sbatch"); }
fs::path ClusterJob::groupFolder(int g) const { return folder_ / ("g" + std::to_string(g)); }
fs::path ClusterJob::statusFile(int g, int k) const { return groupFolder(g) / ("task_" + std::to_string(k) + ".status"); }
fs::path ClusterJob::workspace(int g, int k) const { return groupFolder(g) / ("chunk_" + std::to_string(k)); }
fs::path ClusterJob::recording() const { return folder_.parent_path().parent_path().parent_path(); }

bool ClusterJob::finished(int g, int k) const {
  std::ifstream in(statusFile(g, k));
  std::string s;
  return in && (in >> s) && s == "0";
}

std::vector<std::string> ClusterJob::submitGroup(int g, const std::vector<int>& only, const CommandRunnerFn& run, const std::string& afterJob) {
  std::vector<int> list = only;
  if (list.empty())
    for (int k = 0; k < tasks(g); ++k) list.push_back(k);
  std::string array;
  for (int k : list) array += (array.empty() ? "" : ",") + std::to_string(k);
  const std::string logs = (folder_ / "logs").string();
  // The log paths go as arguments, not into the scripts: any folder name works.
  std::vector<std::string> argv{"sbatch", "--parsable", "--array=" + array, "--output=" + logs + "/g" + std::to_string(g) + "_%a_%A.log"};
  if (!afterJob.empty()) argv.push_back("--dependency=afterok:" + afterJob);
  argv.push_back(groupScript(g).string());
  const auto a = run(argv);
  const auto id = parsableJobId(a.out);
  if (a.exit_code != 0 || !id) throw std::runtime_error("sbatch " + groupScript(g).string() + ": " + a.out);
  const auto f = run({"sbatch", "--parsable", "--dependency=afterany:" + *id, "--output=" + logs + "/finish_g" + std::to_string(g) + "_%j.log",
                      finishScript(g).string()});
  const auto fid = parsableJobId(f.out);
  if (f.exit_code != 0 || !fid) {
    run({"scancel", *id});  // no array without the job that finishes it
    throw std::runtime_error("sbatch " + finishScript(g).string() + ": " + f.out);
  }
  plan_.groups[static_cast<std::size_t>(g)].state = "queued";
  plan_.slurm.push_back({.group = g, .tasks = list, .array_job = *id, .finish_job = *fid, .submitted = io::utcStamp()});
  save();
  return {*id, *fid};
}

std::vector<std::string> ClusterJob::submit(const CommandRunnerFn& run) {
  const PlanLock lock(folder_);
  return submitGroup(0, {}, run, {});
}

bool ClusterJob::mergeGroup(int g, std::ostringstream& out, std::string& summary) {
  auto& group = plan_.groups[static_cast<std::size_t>(g)];
  // The merge writes into the plan's recording: only the one this job folder lies in.
  std::error_code ec;
  if (!fs::equivalent(plan_.sequence, recording(), ec))
    throw io::FormatError(folder_ / "plan.json", "sequence " + plan_.sequence + " is not the recording it lies in, " + recording().string());
  const auto loaded = io::loadSequence(plan_.sequence);
  if (!loaded.sequence) throw io::FormatError(plan_.sequence, "the recording cannot be read for the merge");
  std::vector<ChunkResult> done;
  for (const auto& c : plan_.chunks)
    if (finished(g, c.index)) done.push_back({c, workspace(g, c.index)});
  MergeReport merged;
  try {
    merged = mergeChunks(*loaded.sequence, plan_.chunks, done, name() + "-g" + std::to_string(g));
  } catch (const std::exception& e) {
    // Said in the plan, so that `hocap jobs` shows it; `hocap jobs SEQ --finish G` tries again.
    group.state = "queued";
    plan_.state = "merge failed";
    summary = "group " + std::to_string(g) + ": the merge failed: " + e.what() + " (hocap jobs SEQ --finish " + std::to_string(g) + " retries it)";
    group.summary = summary;
    save();
    return false;
  }
  out << "group " << g << " (" << joined(group.stages, ",") << "): " << done.size() << " of " << plan_.chunks.size() << " chunks merged, " << merged.files
      << " files written";
  group.merged_files = merged.files;
  group.missing_frames = merged.missing;
  for (const auto& r : merged.missing) out << "; frames " << r.begin << ":" << r.end << " failed " << plan_.retries + 1 << " times and are missing";
  for (const auto& n : merged.notes) out << "; " << n;
  return true;
}

int ClusterJob::finishGroup(int g, const CommandRunnerFn& run, std::string& summary) {
  const PlanLock lock(folder_);
  *this = open(recording(), name());  // as it is now, under the lock
  auto& group = plan_.groups[static_cast<std::size_t>(g)];
  // Only the group's latest finish job acts (or a person, outside Slurm): a second one, or a
  // requeued one, must not merge twice or submit the next group twice.
  const char* self = std::getenv("SLURM_JOB_ID");
  std::string latest;
  for (const auto& e : plan_.slurm)
    if (e.group == g) latest = e.finish_job;
  if (group.state != "queued" || (self && *self && latest != self)) {
    summary = "group " + std::to_string(g) + ": " + group.state + "; this finish job has nothing to do";
    return 0;
  }
  const std::string after = self && *self ? std::string(self) : std::string();
  std::vector<int> failed, retry;
  for (int k = 0; k < tasks(g); ++k)
    if (!finished(g, k)) failed.push_back(k);
  for (int k : failed)
    if (++group.attempts[k] <= plan_.retries) retry.push_back(k);
  std::ostringstream out;
  if (!retry.empty()) {
    save();
    submitGroup(g, retry, run, after);
    out << "group " << g << ": " << retry.size() << " task(s) resubmitted:";
    for (int k : retry) out << " " << k << " (attempt " << group.attempts[k] + 1 << ")";
    summary = out.str();
    return 0;
  }
  const bool ok = failed.empty();
  if (group.chunked) {
    if (!mergeGroup(g, out, summary)) return 1;
  } else {
    out << "group " << g << " (" << joined(group.stages, ",") << "): " << (ok ? "done" : "failed");
  }
  group.state = ok ? "done" : "failed";
  summary = out.str();
  group.summary = summary;
  if (!ok) {
    plan_.state = "failed";
    save();
    return 1;
  }
  if (g + 1 < groups()) {
    save();
    submitGroup(g + 1, {}, run, after);
  } else {
    plan_.state = "done";
    plan_.finished = io::utcStamp();
    save();
  }
  return 0;
}

nlohmann::json ClusterJob::status(const CommandRunnerFn& run) const {
  const auto q = run({"squeue", "--me", "-h", "-r", "-o", "%i %T"});
  std::set<std::string> ids;
  for (const auto& s : plan_.slurm) ids.insert(s.array_job);
  const auto queued = queuedTasks(q.out, ids);  // what Slurm still holds of this job
  nlohmann::json out{{"job", name()}, {"state", plan_.state}, {"sequence", plan_.sequence}, {"groups", nlohmann::json::array()},
                     {"squeue", q.exit_code == 0}};
  for (int g = 0; g < groups(); ++g) {
    const auto& group = plan_.groups[static_cast<std::size_t>(g)];
    nlohmann::json gj{{"stages", group.stages}, {"chunked", group.chunked}, {"state", group.state}, {"tasks", nlohmann::json::array()}};
    if (group.summary) gj["summary"] = *group.summary;
    for (int k = 0; k < tasks(g); ++k) {
      std::string state = finished(g, k) ? "finished" : "";
      int runs = 0;  // submissions that held this task
      for (const auto& s : plan_.slurm) {
        if (s.group != g) continue;
        if (state.empty())
          if (const auto it = queued.find(s.array_job); it != queued.end() && it->second.count(k)) state = it->second.at(k);
        runs += static_cast<int>(std::count(s.tasks.begin(), s.tasks.end(), k));
      }
      if (state.empty()) state = group.state == "waiting" ? "waiting" : "not finished";
      nlohmann::json t{{"task", k}, {"state", state}, {"attempts", runs}};
      if (group.chunked) {
        const auto& core = plan_.chunks[static_cast<std::size_t>(k)].core;
        t["frames"] = {core.begin, core.end};
      }
      gj["tasks"].push_back(t);
    }
    out["groups"].push_back(gj);
  }
  return out;
}

}  // namespace hocap::pipeline
