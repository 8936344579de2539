// `hocap qa ROOT_OR_SEQ... [--json] [--threads N]`: the dataset quality scan. Every recording
// under the folders, findings ranked over the whole dataset (architecture.md, qa). Exits 2 when
// a finding of kind `file` was made or no recording was found, else 0.
#include <iomanip>
#include <iostream>

#include "commands.h"
#include "qa/dataset_scan.h"

namespace hocap::cli {
namespace {

struct QaOptions {
  std::vector<std::string> roots;
  bool json = false;
  int threads = 0;
  int top = 10;
};

int runQa(const QaOptions& o) {
  std::vector<std::filesystem::path> roots(o.roots.begin(), o.roots.end());
  const auto folders = qa::findRecordings(roots);
  if (folders.empty()) {
    std::cerr << "hocap qa: no recording (a folder with meta.yaml) under";
    for (const auto& r : o.roots) std::cerr << " " << r;
    std::cerr << "\n";
    return 2;
  }
  qa::ScanOptions options;
  options.threads = o.threads;
  options.progress = [](int done, int total) { std::cerr << "\rhocap qa: " << done << "/" << total << " recordings scanned" << std::flush; };
  const auto results = qa::scanRecordings(folders, options);
  std::cerr << "\n";
  if (o.json) {
    std::cout << qa::toJson(results).dump(2) << "\n";
  } else {
    for (const auto& r : results) {
      std::cout << std::fixed << std::setprecision(1) << r.score() << "  " << r.path.string() << "  (" << r.findings.size() << " findings)\n";
      for (std::size_t i = 0; i < r.findings.size() && static_cast<int>(i) < o.top; ++i) {
        const auto& f = r.findings[i];
        std::cout << "    " << std::setw(7) << f.score << "  " << f.kind << "  " << f.track << "  frames " << f.frames.text() << "  " << f.detail << "\n";
      }
      for (const auto& n : r.notes) std::cout << "    note: " << n << "\n";
      if (static_cast<int>(r.findings.size()) > o.top) std::cout << "    ... " << r.findings.size() - static_cast<std::size_t>(o.top) << " more (--json lists all)\n";
    }
  }
  return qa::hasFileFinding(results) ? 2 : 0;
}

}  // namespace

CommandRunner addQaCommand(CLI::App& app) {
  auto opt = std::make_shared<QaOptions>();
  auto* cmd = app.add_subcommand("qa", "Find what is wrong in the recordings under the folders, without ground truth, ranked (exit 2 on unreadable files)");
  cmd->add_option("ROOT_OR_SEQ", opt->roots, "dataset roots or recording folders")->required();
  cmd->add_flag("--json", opt->json, "print one JSON document on stdout");
  cmd->add_option("--threads", opt->threads, "recordings scanned at once (0: one per core)");
  cmd->add_option("--top", opt->top, "findings listed per recording (text output)");
  return [opt] { return runQa(*opt); };
}

}  // namespace hocap::cli
