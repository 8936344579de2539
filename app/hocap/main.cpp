#include <CLI/CLI.hpp>
#include <iostream>
#include <map>

#include "commands.h"
#include "version.h"

int main(int argc, char** argv) {
  CLI::App app{"hocap: HO-Cap Studio on the command line (annotation of multi-view hand-object recordings)"};
  app.set_version_flag("--version", std::string("hocap ") + hocap::kVersion);
  app.require_subcommand(1);
  std::map<CLI::App*, hocap::cli::CommandRunner> runners;
  auto add = [&](hocap::cli::CommandRunner runner) { runners[app.get_subcommands({}).back()] = std::move(runner); };
  add(hocap::cli::addInfoCommand(app));
  add(hocap::cli::addSynthCommand(app));
  add(hocap::cli::addRunCommand(app));
  add(hocap::cli::addBenchCommand(app));
  add(hocap::cli::addEvalCommand(app));
  add(hocap::cli::addExportCommand(app));
  add(hocap::cli::addHandsCommand(app));
  add(hocap::cli::addObjectsCommand(app));
  add(hocap::cli::addLabelsCommand(app));
  add(hocap::cli::addSubmitCommand(app));
  add(hocap::cli::addJobsCommand(app));
  add(hocap::cli::addImportBagCommand(app));
  add(hocap::cli::addFixCommand(app));
  add(hocap::cli::addQaCommand(app));
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help, --version
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  for (auto* sub : app.get_subcommands()) {
    try {
      return runners.at(sub)();
    } catch (const std::exception& e) {
      std::cerr << "hocap " << sub->get_name() << ": " << e.what() << "\n";
      return 1;
    }
  }
  return 2;
}
