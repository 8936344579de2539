#pragma once
// The options of a run request, declared once for `hocap run` and `hocap submit`: a job on the
// cluster takes exactly what a local run takes, and `RunRequest::runOptions` hands them on.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "pipeline/run_request.h"

namespace hocap::cli {

// Everything but SEQ, --stages, --frames, --threads and --workspace (the commands differ there).
// `params` collects --param STAGE.KEY=VALUE texts, parsed by applyParams.
void addRunRequestOptions(CLI::App* cmd, pipeline::RunRequest& request, std::vector<std::string>& params);
// Throws std::invalid_argument ("--param ...: ...") on an unknown key or a value out of range.
void applyParams(const std::vector<std::string>& params, pipeline::RunRequest& request);

}  // namespace hocap::cli
