#pragma once
// The sbatch scripts of a cluster job: per stage group, the array script whose task k runs
// `hocap run` on chunk k (or once on all frames) and marks itself finished only when the run
// succeeded, and the finish script that runs `hocap jobs --finish` after the group ended.
// Everything from outside (paths, --param values) goes into them quoted for /bin/sh.
#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/job_plan.h"

namespace hocap::pipeline {

// For /bin/sh: 'it'\''s' quoting, safe for any text without a NUL.
std::string shellQuote(const std::string& s);

// `groupDir`: where task k writes task_k.status and, in a chunked group, runs in the
// workspace chunk_k.
std::string groupScriptText(const JobPlan& plan, int group, const std::filesystem::path& groupDir);
std::string finishScriptText(const JobPlan& plan, int group);

}  // namespace hocap::pipeline
