#include "pipeline/job_scripts.h"

#include <sstream>

namespace hocap::pipeline {

std::string shellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

namespace {

std::string joined(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

void header(std::ostringstream& s, const JobPlan& plan, const std::string& name, int cpus) {
  s << "#SBATCH --job-name=hocap-" << plan.job << "-" << name << "\n"
    << "#SBATCH --cpus-per-task=" << cpus << "\n";
}

}  // namespace

std::string groupScriptText(const JobPlan& plan, int g, const std::filesystem::path& dir) {
  const auto& group = plan.groups.at(static_cast<std::size_t>(g));
  const std::string stages = joined(group.stages, ",");
  std::string extra;
  for (const auto& a : plan.run_args) extra += " " + shellQuote(a);
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# hocap submit: stages " << stages << " of " << plan.sequence << (group.chunked ? ", one array task per chunk of frames" : ", once on all frames")
    << "\n";
  header(s, plan, "g" + std::to_string(g), plan.threads);
  if (!plan.partition.empty()) s << "#SBATCH --partition=" << plan.partition << "\n";
  s << "set -u\nk=${SLURM_ARRAY_TASK_ID:-0}\n";
  s << "status=" << shellQuote(dir.string()) << "/task_$k.status\n"
    << "mkdir -p " << shellQuote(dir.string()) << "\nrm -f \"$status\"\n";
  if (group.chunked) {
    s << "FRAMES=(";
    for (const auto& c : plan.chunks) s << " " << c.frames.text();
    s << " )\nws=" << shellQuote(dir.string()) << "/chunk_$k\n"
      << "rm -rf \"$ws\"  # a retry starts clean\n"
      << shellQuote(plan.hocap) << " run " << shellQuote(plan.sequence) << " --stages " << stages << " --frames \"${FRAMES[$k]}\" --workspace \"$ws\" --threads "
      << plan.threads << extra << "\n";
  } else {
    s << shellQuote(plan.hocap) << " run " << shellQuote(plan.sequence) << " --stages " << stages << " --threads " << plan.threads << extra << "\n";
  }
  s << "rc=$?\n"
    << "# Finished only when the run succeeded: a cancelled or lost task leaves no status.\n"
    << "if [ $rc -eq 0 ]; then echo 0 > \"$status.tmp\" && mv \"$status.tmp\" \"$status\"; fi\nexit $rc\n";
  return s.str();
}

std::string finishScriptText(const JobPlan& plan, int g) {
  std::ostringstream f;
  f << "#!/bin/bash\n# hocap submit: after group " << g << " ended, retry or merge, and go on\n";
  header(f, plan, "f" + std::to_string(g), 1);
  f << "#SBATCH --no-requeue\n";
  if (!plan.partition.empty()) f << "#SBATCH --partition=" << plan.partition << "\n";
  f << shellQuote(plan.hocap) << " jobs " << shellQuote(plan.sequence) << " --job " << plan.job << " --finish " << g << "\n";
  return f.str();
}

}  // namespace hocap::pipeline
