#include "pipeline/job_plan.h"

#include "io/format_error.h"
#include "io/yaml_fields.h"

namespace hocap::pipeline {
namespace fs = std::filesystem;

int JobPlan::tasks(int group) const { return groups.at(static_cast<std::size_t>(group)).chunked ? static_cast<int>(chunks.size()) : 1; }

nlohmann::json toJson(const JobPlan& p) {
  nlohmann::json j{{"job", p.job},
                   {"sequence", p.sequence},
                   {"num_frames", p.num_frames},
                   {"created", p.created},
                   {"hocap", p.hocap},
                   {"chunk_frames", p.chunk_frames},
                   {"overlap", p.overlap},
                   {"retries", p.retries},
                   {"threads", p.threads},
                   {"partition", p.partition},
                   {"run_args", p.run_args},
                   {"state", p.state},
                   {"chunks", nlohmann::json::array()},
                   {"groups", nlohmann::json::array()},
                   {"slurm", nlohmann::json::array()}};
  if (p.finished) j["finished"] = *p.finished;
  for (const auto& c : p.chunks) j["chunks"].push_back(toJson(c));
  for (const auto& g : p.groups) {
    nlohmann::json attempts = nlohmann::json::object();
    for (const auto& [task, n] : g.attempts) attempts[std::to_string(task)] = n;
    nlohmann::json gj{{"stages", g.stages}, {"chunked", g.chunked}, {"state", g.state}, {"attempts", attempts}};
    if (g.summary) gj["summary"] = *g.summary;
    if (g.merged_files) gj["merged_files"] = *g.merged_files;
    if (g.missing_frames) {
      gj["missing_frames"] = nlohmann::json::array();
      for (const auto& r : *g.missing_frames) gj["missing_frames"].push_back({r.begin, r.end});
    }
    j["groups"].push_back(gj);
  }
  for (const auto& s : p.slurm)
    j["slurm"].push_back({{"group", s.group}, {"tasks", s.tasks}, {"array_job", s.array_job}, {"finish_job", s.finish_job}, {"submitted", s.submitted}});
  return j;
}

namespace {

// The checks of one file: each names the key it refuses.
struct Reader {
  const fs::path& file;

  void need(bool ok, const std::string& what) const {
    if (!ok) throw io::FormatError(file, what);
  }
  int integer(const nlohmann::json& v, const std::string& where, int lo) const {
    const int n = io::jsonIntValue(v, where, file);
    need(n >= lo, where + " is below " + std::to_string(lo));
    return n;
  }
  FrameRange range(const nlohmann::json& v, const std::string& where) const {
    need(v.is_array() && v.size() == 2, where + ": expected [A, B]");
    const int a = io::jsonIntValue(v[0], where + "[0]", file), b = io::jsonIntValue(v[1], where + "[1]", file);
    need(a >= 0 && a <= b, where + ": expected [A, B] with 0 <= A <= B");
    return {a, b};
  }
  std::string text(const nlohmann::json& v, const std::string& where) const {
    need(v.is_string(), where + ": expected a text");
    return v.get<std::string>();
  }
  // Keys hocap submit writes but the job only reports: their default when absent (older
  // or hand-written plans), checked when present.
  std::string textOr(const nlohmann::json& j, const char* key, const std::string& fallback) const {
    return j.contains(key) ? text(j[key], key) : fallback;
  }
  int integerOr(const nlohmann::json& j, const char* key, int fallback) const { return j.contains(key) ? integer(j[key], key, 0) : fallback; }
};

}  // namespace

JobPlan jobPlanFromJson(const nlohmann::json& j, const std::string& folderName, const fs::path& file) {
  const Reader r{file};
  r.need(j.is_object(), "expected a JSON object");
  for (const char* key : {"job", "sequence", "state"}) r.need(j.contains(key) && j[key].is_string(), std::string(key) + ": expected a text");
  JobPlan p;
  p.job = j["job"].get<std::string>();
  p.sequence = j["sequence"].get<std::string>();
  p.state = j["state"].get<std::string>();
  // The job's name makes paths (jobs/<name>): it is the folder's own name, nothing else.
  r.need(p.job == folderName, "job is '" + p.job + "', not its folder's name");
  r.need(j.contains("retries"), "retries: missing");
  p.retries = r.integer(j["retries"], "retries", 0);
  p.num_frames = r.integerOr(j, "num_frames", 0);
  p.chunk_frames = r.integerOr(j, "chunk_frames", 0);
  p.overlap = r.integerOr(j, "overlap", 0);
  p.threads = r.integerOr(j, "threads", 1);
  p.created = r.textOr(j, "created", "");
  p.hocap = r.textOr(j, "hocap", "");
  p.partition = r.textOr(j, "partition", "");
  if (j.contains("finished")) p.finished = r.text(j["finished"], "finished");
  if (j.contains("run_args")) {
    r.need(j["run_args"].is_array(), "run_args: expected a list");
    for (const auto& a : j["run_args"]) p.run_args.push_back(r.text(a, "run_args"));
  }
  for (const char* key : {"chunks", "groups", "slurm"}) r.need(j.contains(key) && j[key].is_array(), std::string(key) + ": expected a list");
  for (std::size_t k = 0; k < j["chunks"].size(); ++k) {
    const auto& c = j["chunks"][k];
    const std::string where = "chunks[" + std::to_string(k) + "]";
    r.need(c.is_object() && c.contains("index") && c.contains("frames") && c.contains("core"), where + ": expected index, frames and core");
    r.need(io::jsonIntValue(c["index"], where + ".index", file) == static_cast<int>(k), where + ".index is not " + std::to_string(k));
    p.chunks.push_back({static_cast<int>(k), r.range(c["frames"], where + ".frames"), r.range(c["core"], where + ".core")});
  }
  for (std::size_t g = 0; g < j["groups"].size(); ++g) {
    const auto& gj = j["groups"][g];
    const std::string where = "groups[" + std::to_string(g) + "]";
    r.need(gj.is_object(), where + ": expected an object");
    GroupPlan group;
    r.need(gj.contains("stages") && gj["stages"].is_array(), where + ".stages: expected a list");
    for (const auto& st : gj["stages"]) {
      r.need(st.is_string(), where + ".stages: expected stage names");
      group.stages.push_back(st.get<std::string>());
    }
    r.need(gj.contains("chunked") && gj["chunked"].is_boolean(), where + ".chunked: expected true or false");
    group.chunked = gj["chunked"].get<bool>();
    r.need(gj.contains("state") && gj["state"].is_string(), where + ".state: expected a text");
    group.state = gj["state"].get<std::string>();
    r.need(gj.contains("attempts") && gj["attempts"].is_object(), where + ".attempts: expected an object");
    for (const auto& [task, n] : gj["attempts"].items()) {
      const int count = r.integer(n, where + ".attempts." + task, 0);
      int index = -1;
      try {
        std::size_t used = 0;
        index = std::stoi(task, &used);
        if (used != task.size()) index = -1;
      } catch (const std::exception&) {
      }
      r.need(index >= 0, where + ".attempts." + task + ": not a task number");
      group.attempts[index] = count;
    }
    if (gj.contains("summary")) group.summary = r.text(gj["summary"], where + ".summary");
    if (gj.contains("merged_files")) group.merged_files = r.integer(gj["merged_files"], where + ".merged_files", 0);
    if (gj.contains("missing_frames")) {
      r.need(gj["missing_frames"].is_array(), where + ".missing_frames: expected a list");
      group.missing_frames.emplace();
      for (std::size_t m = 0; m < gj["missing_frames"].size(); ++m)
        group.missing_frames->push_back(r.range(gj["missing_frames"][m], where + ".missing_frames[" + std::to_string(m) + "]"));
    }
    p.groups.push_back(std::move(group));
  }
  for (std::size_t i = 0; i < j["slurm"].size(); ++i) {
    const auto& e = j["slurm"][i];
    const std::string where = "slurm[" + std::to_string(i) + "]";
    r.need(e.is_object() && e.contains("group") && e.contains("tasks") && e.contains("array_job") && e.contains("finish_job"),
           where + ": expected group, tasks, array_job and finish_job");
    SlurmSubmission s;
    s.group = r.integer(e["group"], where + ".group", 0);
    r.need(e["tasks"].is_array(), where + ".tasks: expected a list");
    for (const auto& t : e["tasks"]) s.tasks.push_back(r.integer(t, where + ".tasks", 0));
    r.need(e["array_job"].is_string() && e["finish_job"].is_string(), where + ": job ids are texts");
    s.array_job = e["array_job"].get<std::string>();
    s.finish_job = e["finish_job"].get<std::string>();
    if (e.contains("submitted")) s.submitted = r.text(e["submitted"], where + ".submitted");
    p.slurm.push_back(std::move(s));
  }
  return p;
}

}  // namespace hocap::pipeline
