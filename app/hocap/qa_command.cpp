// `hocap qa ROOT_OR_SEQ... [--json] [--report DIR] [--csv FILE] [--threads N] [--rescan]`: the
// dataset quality scan. Every recording under the folders, findings ranked over the whole
// dataset (architecture.md, qa); recordings unchanged since their last scan keep its findings
// (processed/qa/). Exits 2 when a finding of kind `file` was made or no recording was found.
#include <iomanip>
#include <iostream>

#include "commands.h"
#include "io/atomic_write.h"
#include "qa/dataset_scan.h"
#include "qa/qa_report.h"

namespace hocap::cli {
namespace {

struct QaOptions {
  std::vector<std::string> roots;
  bool json = false;
  std::string report;
  std::string csv;
  int threads = 0;
  int top = 10;
  bool rescan = false;
  std::string mano_dir;
};

void printText(const std::vector<qa::RecordingFindings>& results, int top) {
  for (const auto& r : results) {
    std::cout << std::fixed << std::setprecision(1) << r.score() << "  " << r.path.string() << "  (" << r.findings.size() << " findings)\n";
    for (std::size_t i = 0; i < r.findings.size() && static_cast<int>(i) < top; ++i) {
      const auto& f = r.findings[i];
      std::cout << "    " << std::setw(7) << f.score << "  " << f.kind << "  " << f.track << (f.serial.empty() || f.serial == f.track ? "" : " @" + f.serial)
                << "  frames " << f.frames.text() << "  " << f.detail << "\n";
    }
    for (const auto& n : r.notes) std::cout << "    note: " << n << "\n";
    if (static_cast<int>(r.findings.size()) > top) std::cout << "    ... " << r.findings.size() - static_cast<std::size_t>(top) << " more (--json lists all)\n";
  }
}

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
  options.reuse = !o.rescan;
  options.mano_dir = o.mano_dir;
  options.progress = [](int done, int total) { std::cerr << "\rhocap qa: " << done << "/" << total << " recordings" << std::flush; };
  const auto scan = qa::scanRecordings(folders, options);
  std::cerr << "\rhocap qa: " << scan.recordings.size() << " recordings, " << scan.reused << " of " << scan.recordings.size()
            << " unchanged since their last scan\n";
  if (!o.report.empty()) {
    try {
      qa::ReportOptions ro;
      ro.threads = o.threads;
      ro.mano_dir = o.mano_dir;
      qa::writeReport(o.report, scan, ro);
      std::cerr << "hocap qa: report in " << (std::filesystem::path(o.report) / "index.html").string() << "\n";
    } catch (const std::exception& e) {
      std::cerr << "hocap qa: the report could not be written: " << e.what() << "\n";
      return 1;
    }
  }
  if (!o.csv.empty()) {
    try {
      io::writeFileAtomic(o.csv, qa::toCsv(scan.recordings));
    } catch (const std::exception& e) {
      std::cerr << "hocap qa: " << o.csv << ": cannot be written: " << e.what() << "\n";
      return 1;
    }
  }
  if (o.json)
    std::cout << qa::toJson(scan.recordings).dump(2) << "\n";
  else
    printText(scan.recordings, o.top);
  return qa::hasFileFinding(scan.recordings) ? 2 : 0;
}

}  // namespace

CommandRunner addQaCommand(CLI::App& app) {
  auto opt = std::make_shared<QaOptions>();
  auto* cmd = app.add_subcommand("qa", "Find what is wrong in the recordings under the folders, without ground truth, ranked (exit 2 on unreadable files)");
  cmd->add_option("ROOT_OR_SEQ", opt->roots, "dataset roots or recording folders")->required();
  cmd->add_flag("--json", opt->json, "print one JSON document on stdout");
  cmd->add_option("--report", opt->report, "write the dataset report there (index.html, per recording: thumbnails, plots, qa_frames.csv)");
  cmd->add_option("--csv", opt->csv, "write the findings there as CSV, one a row");
  cmd->add_option("--threads", opt->threads, "recordings scanned at once (0: one per core)");
  cmd->add_option("--top", opt->top, "findings listed per recording (text output)");
  cmd->add_option("--mano-dir", opt->mano_dir, "where the MANO models are looked for first (then $HOCAP_MANO_DIR, the dataset root's mano_models/)");
  cmd->add_flag("--rescan", opt->rescan, "scan every recording again, even those unchanged since their last scan");
  return [opt] { return runQa(*opt); };
}

}  // namespace hocap::cli
