#include "pipeline/cluster_job.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <optional>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "io/atomic_write.h"
#include "io/file_lock.h"
#include "io/format_error.h"
#include "io/utc_time.h"
#include "io/yaml_fields.h"
#include "pipeline/chunk_merge.h"
#include "io/layout_paths.h"

namespace hocap::pipeline {
namespace fs = std::filesystem;

namespace {

// For /bin/sh: 'it'\''s' quoting, safe for any path.
std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string joined(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

// "3", "0-3", "0-3%2", "[2-3,5]" as Slurm prints array tasks: the task numbers.
std::vector<int> expandTasks(std::string text) {
  std::vector<int> out;
  if (!text.empty() && text.front() == '[') text = text.substr(1, text.find(']') - 1);
  text = text.substr(0, text.find('%'));
  std::stringstream parts(text);
  for (std::string part; std::getline(parts, part, ',');) {
    if (part.empty()) continue;
    const auto dash = part.find('-');
    try {
      const int a = std::stoi(part.substr(0, dash));
      const int b = dash == std::string::npos ? a : std::stoi(part.substr(dash + 1));
      for (int k = a; k <= b; ++k) out.push_back(k);
    } catch (const std::exception&) {
    }
  }
  return out;
}

// sbatch --parsable prints "<id>" or "<id>;<cluster>" on a line of its own; a site's
// job_submit messages may come before it.
std::optional<std::string> jobIdIn(const std::string& out) {
  std::istringstream lines(out);
  std::optional<std::string> id;
  for (std::string line; std::getline(lines, line);) {
    const std::string head = line.substr(0, line.find(';'));
    if (!head.empty() && std::all_of(head.begin(), head.end(), [](unsigned char c) { return std::isdigit(c); })) id = head;
  }
  return id;
}

// One writer of a job's plan at a time (a finish job, `hocap jobs --finish`, the submitter):
// waits for the other; never goes unlocked, two writers would lose a chunk's state.
class PlanLock {
 public:
  explicit PlanLock(const fs::path& folder) : lock_(folder / "plan.lock", io::FileLock::Wait::UntilFree, "is held by another writer") {}

 private:
  io::FileLock lock_;
};

// Every key the methods below read, of the type they read it as: plan.json lies in the
// recording, where anyone may have edited it, and a missing key read from a const json is
// undefined behaviour, a mistyped one an exception far from the file.
void checkPlan(const nlohmann::json& plan, const fs::path& folder, const fs::path& file) {
  const auto need = [&](bool ok, const std::string& what) {
    if (!ok) throw io::FormatError(file, what);
  };
  const auto isInt = [&](const nlohmann::json& v, const std::string& where, int lo) {
    need(io::jsonIntValue(v, where, file) >= lo, where + " is below " + std::to_string(lo));
  };
  const auto isRange = [&](const nlohmann::json& v, const std::string& where) {
    need(v.is_array() && v.size() == 2, where + ": expected [A, B]");
    need(io::jsonIntValue(v[0], where + "[0]", file) >= 0 && io::jsonIntValue(v[0], where + "[0]", file) <= io::jsonIntValue(v[1], where + "[1]", file),
         where + ": expected [A, B] with 0 <= A <= B");
  };
  need(plan.is_object(), "expected a JSON object");
  for (const char* key : {"job", "sequence", "state"}) need(plan.contains(key) && plan[key].is_string(), std::string(key) + ": expected a text");
  // The job's name makes paths (jobs/<name>): it is the folder's own name, nothing else.
  need(plan["job"].get<std::string>() == folder.filename().string(), "job is '" + plan["job"].get<std::string>() + "', not its folder's name");
  need(plan.contains("retries"), "retries: missing");
  isInt(plan["retries"], "retries", 0);
  for (const char* key : {"chunks", "groups", "slurm"}) need(plan.contains(key) && plan[key].is_array(), std::string(key) + ": expected a list");
  for (std::size_t k = 0; k < plan["chunks"].size(); ++k) {
    const auto& c = plan["chunks"][k];
    const std::string where = "chunks[" + std::to_string(k) + "]";
    need(c.is_object() && c.contains("index") && c.contains("frames") && c.contains("core"), where + ": expected index, frames and core");
    need(io::jsonIntValue(c["index"], where + ".index", file) == static_cast<int>(k), where + ".index is not " + std::to_string(k));
    isRange(c["frames"], where + ".frames");
    isRange(c["core"], where + ".core");
  }
  for (std::size_t g = 0; g < plan["groups"].size(); ++g) {
    const auto& group = plan["groups"][g];
    const std::string where = "groups[" + std::to_string(g) + "]";
    need(group.is_object(), where + ": expected an object");
    need(group.contains("stages") && group["stages"].is_array(), where + ".stages: expected a list");
    for (const auto& st : group["stages"]) need(st.is_string(), where + ".stages: expected stage names");
    need(group.contains("chunked") && group["chunked"].is_boolean(), where + ".chunked: expected true or false");
    need(group.contains("state") && group["state"].is_string(), where + ".state: expected a text");
    need(group.contains("attempts") && group["attempts"].is_object(), where + ".attempts: expected an object");
    for (const auto& [task, n] : group["attempts"].items()) isInt(n, where + ".attempts." + task, 0);
    if (group.contains("summary")) need(group["summary"].is_string(), where + ".summary: expected a text");
  }
  for (std::size_t i = 0; i < plan["slurm"].size(); ++i) {
    const auto& e = plan["slurm"][i];
    const std::string where = "slurm[" + std::to_string(i) + "]";
    need(e.is_object() && e.contains("group") && e.contains("tasks") && e.contains("array_job") && e.contains("finish_job"),
         where + ": expected group, tasks, array_job and finish_job");
    isInt(e["group"], where + ".group", 0);
    need(e["tasks"].is_array(), where + ".tasks: expected a list");
    for (const auto& t : e["tasks"]) isInt(t, where + ".tasks", 0);
    need(e["array_job"].is_string() && e["finish_job"].is_string(), where + ": job ids are texts");
  }
}

}  // namespace

CommandResult runCommand(const std::vector<std::string>& argv) {
  std::string cmd;
  for (const auto& a : argv) cmd += quote(a) + " ";
  cmd += "2>&1";
  CommandResult r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  for (std::size_t n; (n = std::fread(buf.data(), 1, buf.size(), p)) > 0;) r.out.append(buf.data(), n);
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

ClusterJob ClusterJob::create(const io::Sequence& seq, const SubmitOptions& o, const std::string& name) {
  const fs::path folder = seq.folder / io::paths::kProcessed / io::paths::kJobsFolder / name;
  // Written into shell scripts: a newline would end a line there.
  if (fs::absolute(seq.folder).string().find('\n') != std::string::npos || o.hocap.string().find('\n') != std::string::npos)
    throw io::FormatError(seq.folder, "a path with a newline cannot go into a job script");
  if (!std::all_of(o.partition.begin(), o.partition.end(), [](unsigned char c) { return std::isalnum(c) || c == '_' || c == '-' || c == '.' || c == ','; }))
    throw std::invalid_argument("--partition " + o.partition + ": not a Slurm partition name");
  fs::create_directories(folder.parent_path());
  if (!fs::create_directory(folder)) throw io::FormatError(folder, "a job of that name exists already");
  const auto chunks = planChunks(seq.numFrames(), o.chunk_frames, o.overlap);
  nlohmann::json plan{{"job", name},
                      {"sequence", fs::absolute(seq.folder).lexically_normal().string()},
                      {"num_frames", seq.numFrames()},
                      {"created", io::utcStamp()},
                      {"hocap", o.hocap.string()},
                      {"chunk_frames", o.chunk_frames},
                      {"overlap", o.overlap},
                      {"retries", o.retries},
                      {"threads", o.threads},
                      {"partition", o.partition},
                      {"run_args", o.run_args},
                      {"state", o.dry_run ? "dry-run" : "submitted"},
                      {"chunks", nlohmann::json::array()},
                      {"groups", nlohmann::json::array()},
                      {"slurm", nlohmann::json::array()}};
  for (const auto& c : chunks) plan["chunks"].push_back(toJson(c));
  for (const auto& g : groupStages(o.stages))
    plan["groups"].push_back({{"stages", g.stages}, {"chunked", g.chunked}, {"state", "waiting"}, {"attempts", nlohmann::json::object()}});
  fs::create_directories(folder / "logs");
  if (o.dry_run) io::writeFileAtomic(folder / "dry-run", std::string_view("written by hocap submit --dry-run; never submitted\n"));
  ClusterJob job(folder, plan);
  const std::string seqPath = plan["sequence"].get<std::string>();
  std::string extra;
  for (const auto& a : o.run_args) extra += " " + quote(a);
  for (int g = 0; g < job.groups(); ++g) {
    const auto& group = plan["groups"][static_cast<std::size_t>(g)];
    const bool chunked = group["chunked"].get<bool>();
    const std::string stages = joined(group["stages"].get<std::vector<std::string>>(), ",");
    std::ostringstream s;
    s << "#!/bin/bash\n"
      << "# hocap submit: stages " << stages << " of " << seqPath << (chunked ? ", one array task per chunk of frames" : ", once on all frames")
      << "\n#SBATCH --job-name=hocap-" << name << "-g" << g << "\n"
      << "#SBATCH --cpus-per-task=" << o.threads << "\n";
    if (!o.partition.empty()) s << "#SBATCH --partition=" << o.partition << "\n";
    s << "set -u\nk=${SLURM_ARRAY_TASK_ID:-0}\n";
    const fs::path dir = folder / ("g" + std::to_string(g));
    s << "status=" << quote(dir.string()) << "/task_$k.status\n"
      << "mkdir -p " << quote(dir.string()) << "\nrm -f \"$status\"\n";
    if (chunked) {
      s << "FRAMES=(";
      for (const auto& c : chunks) s << " " << c.frames.text();
      s << " )\nws=" << quote(dir.string()) << "/chunk_$k\n"
        << "rm -rf \"$ws\"  # a retry starts clean\n"
        << quote(o.hocap.string()) << " run " << quote(seqPath) << " --stages " << stages << " --frames \"${FRAMES[$k]}\" --workspace \"$ws\" --threads "
        << o.threads << extra << "\n";
    } else {
      s << quote(o.hocap.string()) << " run " << quote(seqPath) << " --stages " << stages << " --threads " << o.threads << extra << "\n";
    }
    s << "rc=$?\n"
      << "# Finished only when the run succeeded: a cancelled or lost task leaves no status.\n"
      << "if [ $rc -eq 0 ]; then echo 0 > \"$status.tmp\" && mv \"$status.tmp\" \"$status\"; fi\nexit $rc\n";
    io::writeFileAtomic(job.groupScript(g), s.str());
    fs::permissions(job.groupScript(g), fs::perms::owner_exec, fs::perm_options::add);
    std::ostringstream f;
    f << "#!/bin/bash\n# hocap submit: after group " << g << " ended, retry or merge, and go on\n"
      << "#SBATCH --job-name=hocap-" << name << "-f" << g << "\n"
      << "#SBATCH --cpus-per-task=1\n"
      << "#SBATCH --no-requeue\n";
    if (!o.partition.empty()) f << "#SBATCH --partition=" << o.partition << "\n";
    f << quote(o.hocap.string()) << " jobs " << quote(seqPath) << " --job " << name << " --finish " << g << "\n";
    io::writeFileAtomic(job.finishScript(g), f.str());
    fs::permissions(job.finishScript(g), fs::perms::owner_exec, fs::perm_options::add);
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
  auto plan = io::loadJsonFile(folder / "plan.json");
  checkPlan(plan, folder, folder / "plan.json");
  return ClusterJob(folder, std::move(plan));
}

void ClusterJob::save() const { io::writeFileAtomic(folder_ / "plan.json", plan_.dump(1) + "\n"); }
fs::path ClusterJob::groupScript(int g) const { return folder_ / ("group_" + std::to_string(g) + ".sbatch"); }
fs::path ClusterJob::finishScript(int g) const { return folder_ / ("finish_" + std::to_string(g) + ".sbatch"); }
fs::path ClusterJob::statusFile(int g, int k) const { return folder_ / ("g" + std::to_string(g)) / ("task_" + std::to_string(k) + ".status"); }
fs::path ClusterJob::workspace(int g, int k) const { return folder_ / ("g" + std::to_string(g)) / ("chunk_" + std::to_string(k)); }

int ClusterJob::tasks(int g) const {
  return plan_["groups"][static_cast<std::size_t>(g)]["chunked"].get<bool>() ? static_cast<int>(plan_["chunks"].size()) : 1;
}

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
  // The log paths go as arguments (quoted), not into the scripts: any folder name works.
  std::vector<std::string> argv{"sbatch", "--parsable", "--array=" + array, "--output=" + logs + "/g" + std::to_string(g) + "_%a_%A.log"};
  if (!afterJob.empty()) argv.push_back("--dependency=afterok:" + afterJob);
  argv.push_back(groupScript(g).string());
  const auto a = run(argv);
  const auto id = jobIdIn(a.out);
  if (a.exit_code != 0 || !id) throw std::runtime_error("sbatch " + groupScript(g).string() + ": " + a.out);
  const auto f = run({"sbatch", "--parsable", "--dependency=afterany:" + *id, "--output=" + logs + "/finish_g" + std::to_string(g) + "_%j.log",
                      finishScript(g).string()});
  const auto fid = jobIdIn(f.out);
  if (f.exit_code != 0 || !fid) {
    run({"scancel", *id});  // no array without the job that finishes it
    throw std::runtime_error("sbatch " + finishScript(g).string() + ": " + f.out);
  }
  plan_["groups"][static_cast<std::size_t>(g)]["state"] = "queued";
  plan_["slurm"].push_back({{"group", g}, {"tasks", list}, {"array_job", *id}, {"finish_job", *fid}, {"submitted", io::utcStamp()}});
  save();
  return {*id, *fid};
}

std::vector<std::string> ClusterJob::submit(const CommandRunnerFn& run) {
  const PlanLock lock(folder_);
  return submitGroup(0, {}, run, {});
}

int ClusterJob::finishGroup(int g, const CommandRunnerFn& run, std::string& summary) {
  const PlanLock lock(folder_);
  *this = open(folder_.parent_path().parent_path().parent_path(), name());  // as it is now, under the lock
  auto& group = plan_["groups"][static_cast<std::size_t>(g)];
  // Only the group's latest finish job acts (or a person, outside Slurm): a second one, or a
  // requeued one, must not merge twice or submit the next group twice.
  const char* self = std::getenv("SLURM_JOB_ID");
  std::string latest;
  for (const auto& e : plan_["slurm"])
    if (e["group"].get<int>() == g) latest = e["finish_job"].get<std::string>();
  if (group["state"] != "queued" || (self && *self && latest != self)) {
    summary = "group " + std::to_string(g) + ": " + group["state"].get<std::string>() + "; this finish job has nothing to do";
    return 0;
  }
  const std::string after = self && *self ? std::string(self) : std::string();
  std::vector<int> failed, retry;
  for (int k = 0; k < tasks(g); ++k)
    if (!finished(g, k)) failed.push_back(k);
  const int retries = plan_["retries"].get<int>();
  for (int k : failed) {
    const std::string key = std::to_string(k);
    const int attempts = group["attempts"].value(key, 0) + 1;
    group["attempts"][key] = attempts;
    if (attempts <= retries) retry.push_back(k);
  }
  std::ostringstream out;
  if (!retry.empty()) {
    save();
    submitGroup(g, retry, run, after);
    out << "group " << g << ": " << retry.size() << " task(s) resubmitted:";
    for (int k : retry) out << " " << k << " (attempt " << group["attempts"][std::to_string(k)].get<int>() + 1 << ")";
    summary = out.str();
    return 0;
  }
  const bool chunked = group["chunked"].get<bool>();
  bool ok = failed.empty();
  if (chunked) {
    // The merge writes into the plan's recording: only the one this job folder lies in.
    std::error_code ec;
    const fs::path here = folder_.parent_path().parent_path().parent_path();
    if (!fs::equivalent(plan_["sequence"].get<std::string>(), here, ec))
      throw io::FormatError(folder_ / "plan.json", "sequence " + plan_["sequence"].get<std::string>() + " is not the recording it lies in, " + here.string());
    const auto loaded = io::loadSequence(plan_["sequence"].get<std::string>());
    if (!loaded.sequence) throw io::FormatError(plan_["sequence"].get<std::string>(), "the recording cannot be read for the merge");
    std::vector<Chunk> all;
    std::vector<ChunkResult> done;
    for (const auto& c : plan_["chunks"]) {
      all.push_back(chunkFromJson(c));
      if (finished(g, all.back().index)) done.push_back({all.back(), workspace(g, all.back().index)});
    }
    MergeReport merged;
    try {
      merged = mergeChunks(*loaded.sequence, all, done, name() + "-g" + std::to_string(g));
    } catch (const std::exception& e) {
      // Said in the plan, so that `hocap jobs` shows it; `hocap jobs SEQ --finish G` tries again.
      group["state"] = "queued";
      plan_["state"] = "merge failed";
      group["summary"] = summary = "group " + std::to_string(g) + ": the merge failed: " + e.what() + " (hocap jobs SEQ --finish " + std::to_string(g) + " retries it)";
      save();
      return 1;
    }
    out << "group " << g << " (" << joined(group["stages"].get<std::vector<std::string>>(), ",") << "): " << done.size() << " of " << all.size()
        << " chunks merged, " << merged.files << " files written";
    group["merged_files"] = merged.files;
    group["missing_frames"] = nlohmann::json::array();
    for (const auto& r : merged.missing) {
      group["missing_frames"].push_back({r.begin, r.end});
      out << "; frames " << r.begin << ":" << r.end << " failed " << retries + 1 << " times and are missing";
    }
    for (const auto& n : merged.notes) out << "; " << n;
  } else {
    out << "group " << g << " (" << joined(group["stages"].get<std::vector<std::string>>(), ",") << "): " << (ok ? "done" : "failed");
  }
  group["state"] = ok ? "done" : "failed";
  summary = out.str();
  group["summary"] = summary;
  if (!ok) {
    plan_["state"] = "failed";
    save();
    return 1;
  }
  if (g + 1 < groups()) {
    save();
    submitGroup(g + 1, {}, run, after);
  } else {
    plan_["state"] = "done";
    plan_["finished"] = io::utcStamp();
    save();
  }
  return 0;
}

nlohmann::json ClusterJob::status(const CommandRunnerFn& run) const {
  // What Slurm still holds of this job: task -> state, per array job id.
  std::map<std::string, std::map<int, std::string>> queued;
  const auto q = run({"squeue", "--me", "-h", "-r", "-o", "%i %T"});
  std::set<std::string> ids;
  for (const auto& s : plan_["slurm"]) ids.insert(s["array_job"].get<std::string>());
  std::istringstream lines(q.out);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream w(line);
    std::string id, state;
    if (!(w >> id >> state)) continue;
    const auto us = id.find('_');
    const std::string job = id.substr(0, us);
    if (!ids.count(job)) continue;
    for (int k : us == std::string::npos ? std::vector<int>{0} : expandTasks(id.substr(us + 1))) queued[job][k] = state;
  }
  nlohmann::json out{{"job", name()}, {"state", plan_["state"]}, {"sequence", plan_["sequence"]}, {"groups", nlohmann::json::array()},
                     {"squeue", q.exit_code == 0}};
  for (int g = 0; g < groups(); ++g) {
    const auto& group = plan_["groups"][static_cast<std::size_t>(g)];
    nlohmann::json gj{{"stages", group["stages"]}, {"chunked", group["chunked"]}, {"state", group["state"]}, {"tasks", nlohmann::json::array()}};
    if (group.contains("summary")) gj["summary"] = group["summary"];
    for (int k = 0; k < tasks(g); ++k) {
      std::string state = finished(g, k) ? "finished" : "";
      if (state.empty())
        for (const auto& s : plan_["slurm"])
          if (s["group"].get<int>() == g)
            if (const auto it = queued.find(s["array_job"].get<std::string>()); it != queued.end() && it->second.count(k)) state = it->second.at(k);
      if (state.empty()) state = group["state"] == "waiting" ? "waiting" : "not finished";
      int runs = 0;  // submissions that held this task
      for (const auto& e : plan_["slurm"])
        if (e["group"].get<int>() == g)
          for (const auto& t : e["tasks"]) runs += t.get<int>() == k;
      nlohmann::json t{{"task", k}, {"state", state}, {"attempts", runs}};
      if (group["chunked"].get<bool>()) t["frames"] = plan_["chunks"][static_cast<std::size_t>(k)]["core"];
      gj["tasks"].push_back(t);
    }
    out["groups"].push_back(gj);
  }
  return out;
}

}  // namespace hocap::pipeline
