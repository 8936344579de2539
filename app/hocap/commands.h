#pragma once
// Each command registers its options on the parser and returns the exit code of the contract:
// 0 ok, 1 failure, 2 bad usage or bad input.
#include <CLI/CLI.hpp>
#include <functional>

namespace hocap::cli {

using CommandRunner = std::function<int()>;

CommandRunner addInfoCommand(CLI::App& app);
CommandRunner addSynthCommand(CLI::App& app);
CommandRunner addRunCommand(CLI::App& app);
CommandRunner addBenchCommand(CLI::App& app);
CommandRunner addEvalCommand(CLI::App& app);
CommandRunner addExportCommand(CLI::App& app);
CommandRunner addHandsCommand(CLI::App& app);
CommandRunner addObjectsCommand(CLI::App& app);
CommandRunner addLabelsCommand(CLI::App& app);
CommandRunner addSubmitCommand(CLI::App& app);
CommandRunner addJobsCommand(CLI::App& app);
CommandRunner addImportBagCommand(CLI::App& app);
CommandRunner addFixCommand(CLI::App& app);
CommandRunner addQaCommand(CLI::App& app);

}  // namespace hocap::cli
