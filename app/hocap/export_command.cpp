// `hocap export SEQ --format hocap|bop|coco|yolo|video --out DIR`: the final annotation (the
// labels stage's label files and root poses) written out for other tools. Wiring only: each
// format is a core/export function; this checks the inputs and prints what was written.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <mutex>
#include <sstream>
#include <thread>

#include "commands.h"
#include "export/bop.h"
#include "export/coco.h"
#include "export/export_input.h"
#include "export/hocap_export.h"
#include "export/video.h"
#include "export/yolo.h"
#include "io/format_error.h"
#include "io/sequence.h"

namespace hocap::cli {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kFormats = {"hocap", "bop", "coco", "yolo", "video"};

struct ExportArgs {
  std::string sequence;
  std::string formats;
  std::string out;
  bool images = false;
  int threads = 0;
  bool json = false;
};

// "bop,coco" or "all" -> the formats in kFormats order; empty on an unknown name (`bad` says which).
std::vector<std::string> parseFormats(const std::string& text, std::string& bad) {
  std::vector<std::string> wanted;
  std::stringstream ss(text);
  for (std::string f; std::getline(ss, f, ',');) {
    if (f.empty()) continue;
    if (f == "all") {
      wanted = kFormats;
      continue;
    }
    if (std::find(kFormats.begin(), kFormats.end(), f) == kFormats.end()) {
      bad = f;
      return {};
    }
    if (std::find(wanted.begin(), wanted.end(), f) == wanted.end()) wanted.push_back(f);
  }
  std::vector<std::string> ordered;
  for (const auto& f : kFormats)
    if (std::find(wanted.begin(), wanted.end(), f) != wanted.end()) ordered.push_back(f);
  return ordered;
}

// The first existing part of `out` (itself or a parent) that is not a folder, if any.
std::optional<fs::path> fileInTheWay(const fs::path& out) {
  for (fs::path p = fs::absolute(out); !p.empty(); p = p.parent_path()) {
    std::error_code ec;
    const auto st = fs::status(p, ec);
    if (!ec && fs::exists(st)) return fs::is_directory(st) ? std::nullopt : std::optional<fs::path>(p);
    if (p == p.parent_path()) break;
  }
  return std::nullopt;
}

bool inside(const fs::path& file, const fs::path& dir) {
  const auto rel = fs::absolute(file).lexically_normal().lexically_relative(fs::absolute(dir).lexically_normal());
  return !rel.empty() && *rel.begin() != "..";
}

int runExport(const ExportArgs& a) {
  std::string bad;
  const auto formats = parseFormats(a.formats, bad);
  if (formats.empty()) {
    std::cerr << "hocap export: unknown format '" << (bad.empty() ? a.formats : bad) << "' (hocap, bop, coco, yolo, video, or all)\n";
    return 2;
  }
  if (const auto file = fileInTheWay(a.out)) {
    std::cerr << "hocap export: " << file->string() << ": is a file, not a folder: --out " << a.out << " cannot be created\n";
    return 2;
  }
  const auto load = io::loadSequence(a.sequence);
  if (!load.sequence) {
    for (const auto& p : load.problems) std::cerr << "hocap export: " << p.file << ": " << p.message << "\n";
    return 2;
  }
  for (const auto& p : load.problems) std::cerr << "warning: " << p.file << ": " << p.message << "\n";
  const auto& seq = *load.sequence;

  exporting::ExportInput input;
  try {
    input = exporting::prepareExport(seq);
  } catch (const io::FormatError& e) {
    std::cerr << "hocap export: " << e.what() << "\n";
    return 2;
  }
  for (const auto& w : input.warnings) std::cerr << "warning: " << w << "\n";

  // Threads overlap file flushes (every file is written atomically) more than they compute.
  const int threads = a.threads > 0 ? a.threads : static_cast<int>(std::max(2u, std::thread::hardware_concurrency()));
  const bool tty = isatty(STDERR_FILENO);
  std::mutex printMutex;
  nlohmann::json out{{"sequence", seq.folder.string()}, {"threads", threads}, {"exports", nlohmann::json::array()}};
  for (const auto& format : formats) {
    // One format goes into DIR itself; several each into DIR/<format>.
    const fs::path dir = formats.size() == 1 ? fs::path(a.out) : fs::path(a.out) / format;
    int lastTenth = -1;
    const exporting::ExportProgress progress = [&](int done, int total, const std::string& what) {
      std::lock_guard lock(printMutex);
      if (tty) {
        std::fprintf(stderr, "\rexport %s: %d/%d   ", what.c_str(), done, total);
        if (done == total) std::fprintf(stderr, "\n");
      } else if (total > 0 && done * 10 / total != lastTenth) {
        lastTenth = done * 10 / total;
        std::fprintf(stderr, "export %s: %d/%d\n", what.c_str(), done, total);
      }
    };
    const auto start = std::chrono::steady_clock::now();
    exporting::ExportSummary s;
    try {
      if (format == "hocap") s = exporting::exportHocap(input, dir, progress, {a.images, threads});
      else if (format == "bop") s = exporting::exportBop(input, dir, progress, threads);
      else if (format == "coco") s = exporting::exportCoco(input, dir, progress, threads);
      else if (format == "yolo") s = exporting::exportYolo(input, dir, progress, threads);
      else s = exporting::exportVideo(input, dir, progress);
    } catch (const io::FormatError& e) {
      // A bad input file is bad input (2); a file that cannot be written under --out is a failure (1).
      std::cerr << "hocap export " << format << ": " << e.what() << "\n";
      return inside(e.file(), a.out) ? 1 : 2;
    } catch (const std::invalid_argument& e) {
      std::cerr << "hocap export " << format << ": " << e.what() << "\n";
      return 2;
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (const auto& w : s.warnings) std::cerr << "warning: " << format << ": " << w << "\n";
    out["exports"].push_back({{"format", s.format},
                              {"out", s.out.string()},
                              {"images", s.images},
                              {"instances", s.instances},
                              {"files", s.files},
                              {"detail", s.detail},
                              {"warnings", s.warnings},
                              {"seconds", seconds}});
    if (!a.json) {
      std::printf("%s: %d %s, %d instances, %d files, %s -> %s (%.1f s)\n", s.format.c_str(), s.images, s.format == "video" ? "frames" : "images",
                  s.instances, s.files, s.detail.c_str(), s.out.string().c_str(), seconds);
      std::fflush(stdout);
    }
  }
  if (a.json) std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace

CommandRunner addExportCommand(CLI::App& app) {
  auto a = std::make_shared<ExportArgs>();
  auto* cmd = app.add_subcommand("export", "Write a sequence's final annotation (label files, root poses) as HO-Cap, BOP, COCO, YOLO or a video");
  cmd->add_option("SEQ", a->sequence, "sequence folder (after `hocap run SEQ --stages all`)")->required();
  cmd->add_option("--format", a->formats, "hocap, bop, coco, yolo, video; a comma-separated list or all (then each in DIR/<format>)")->required();
  cmd->add_option("--out", a->out, "output folder")->required();
  cmd->add_flag("--with-images", a->images, "hocap: also copy the colour and depth images");
  cmd->add_option("--threads", a->threads, "worker threads (default: the cores, at least 2); the files do not depend on it");
  cmd->add_flag("--json", a->json, "print one JSON document on stdout");
  return [a] { return runExport(*a); };
}

}  // namespace hocap::cli
