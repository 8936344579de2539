#include "pipeline/runner.h"

#include <chrono>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "io/atomic_write.h"
#include "io/format_error.h"
#include "io/utc_time.h"
#include "io/yaml_fields.h"
#include "pipeline/stage_table.h"
#include "version.h"
#include "io/layout_paths.h"

namespace hocap::pipeline {
namespace {

std::string isoTime(std::chrono::system_clock::time_point t) { return io::utcText(t, io::kIsoSeconds); }

nlohmann::json fileFacts(const std::filesystem::path& p) {
  nlohmann::json j{{"path", p.string()}};
  std::error_code ec;
  if (std::filesystem::is_regular_file(p, ec)) {
    j["size"] = std::filesystem::file_size(p, ec);
    const auto mtime = std::filesystem::last_write_time(p, ec);
    // GCC 12 has no clock_cast: carry the file clock's offset from now over to the system clock.
    const auto sys = std::chrono::time_point_cast<std::chrono::system_clock::duration>(
        mtime - std::filesystem::file_time_type::clock::now() + std::chrono::system_clock::now());
    j["mtime"] = isoTime(sys);
  } else if (std::filesystem::is_directory(p, ec)) {
    j["kind"] = "folder";
  } else {
    j["missing"] = true;
  }
  return j;
}

std::optional<QualityTable> readQuality(const std::filesystem::path& path, int numFrames) {
  if (!std::filesystem::exists(path)) return std::nullopt;
  try {
    return QualityTable::fromJson(io::loadJsonFile(path), path, numFrames);
  } catch (const io::FormatError&) {
    return std::nullopt;  // an unreadable or stale old file is replaced, not merged
  }
}

}  // namespace

const std::vector<std::string>& stageOrder() {
  static const std::vector<std::string> order = [] {
    std::vector<std::string> names;
    for (const auto& s : stageTable()) names.emplace_back(s.name);
    return names;
  }();
  return order;
}

std::vector<std::string> parseStageList(const std::string& list) {
  std::vector<std::string> wanted;
  if (list == "all") {
    // A subject's shape is calibrated once, on request: `all` leaves hand-calibrate out.
    for (const auto& s : stageTable())
      if (s.in_all && s.make) wanted.emplace_back(s.name);
    return wanted;
  }
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    if (!stageInfo(item)) throw std::invalid_argument("unknown stage '" + item + "' (stages: " + stageNamesText() + ")");
    if (!makeStage(item)) throw std::invalid_argument("stage '" + item + "' is not available in this version");
    wanted.push_back(item);
  }
  // Run in pipeline order whatever order they were named in.
  std::vector<std::string> ordered;
  for (const auto& s : stageOrder())
    for (const auto& w : wanted)
      if (w == s && std::find(ordered.begin(), ordered.end(), s) == ordered.end()) ordered.push_back(s);
  if (ordered.empty()) throw std::invalid_argument("no stage named in '" + list + "'");
  return ordered;
}

std::vector<std::string> stagesFor(const io::Sequence& seq, const std::string& list, std::string* note) {
  auto stages = parseStageList(list);
  if (list == "all" && !seq.hololens && std::erase(stages, stage::kHololens) > 0 && note)
    *note = "no HoloLens camera in " + (seq.folder / "meta.yaml").string() + ": stage hololens left out";
  return stages;
}

StageRun runStage(Stage& stage, const StageContext& ctx) {
  StageRun result;
  result.stage = stage.name();
  const auto start = std::chrono::system_clock::now();
  const auto folder = ctx.processed() / stage.recordFolder();
  try {
    StageReport report = stage.run(ctx);
    if (ctx.cancelled()) throw std::runtime_error("cancelled");
    const auto end = std::chrono::system_clock::now();
    if (report.quality) {
      const auto path = folder / io::paths::kQualityRecord;
      const bool fullRun = ctx.frames.begin == 0 && ctx.frames.end == ctx.sequence->numFrames();
      const auto previous = fullRun ? std::nullopt : readQuality(path, ctx.sequence->numFrames());
      const QualityTable q = previous ? report.quality->mergedOver(*previous, ctx.frames) : *report.quality;
      report.outputs.add(path, q.toJson().dump(1) + "\n");
    }
    nlohmann::json run{{"stage", stage.name()},
                       {"tool", "hocap-studio"},
                       {"version", kVersion},
                       {"sequence", ctx.sequence->folder.string()},
                       {"frames", {ctx.frames.begin, ctx.frames.end}},
                       {"threads", ctx.threads},
                       {"parameters", report.parameters},
                       {"start", isoTime(start)},
                       {"end", isoTime(end)},
                       {"seconds", std::chrono::duration<double>(end - start).count()},
                       {"inputs", nlohmann::json::array()},
                       {"outputs", nlohmann::json::array()},
                       {"failures", nlohmann::json::array()}};
    for (const auto& p : report.inputs) run["inputs"].push_back(fileFacts(p));
    for (const auto& p : report.outputs.paths()) run["outputs"].push_back(p.string());
    for (const auto& f : report.failures) run["failures"].push_back({{"frame", f.frame}, {"track", f.track}, {"reason", f.reason}});
    result.run_json = folder / io::paths::kRunRecord;
    report.outputs.add(result.run_json, run.dump(1) + "\n");
    result.backup = report.outputs.commit(ctx.processed(), stage.name());
    result.ok = true;
    result.failed_frames = static_cast<int>(report.failures.size());
  } catch (const std::exception& e) {
    // Earlier results stay; what went wrong is kept beside them, not over them.
    result.error = e.what();
    // A file that is there but unreadable is bad input; a missing one (no prompts yet, an
    // earlier stage not run) is a stage that cannot run yet.
    if (const auto* bad = dynamic_cast<const io::FormatError*>(&e)) {
      std::error_code ec;
      result.bad_input = std::filesystem::is_regular_file(bad->file(), ec);
    }
    nlohmann::json failure{{"stage", stage.name()}, {"error", e.what()}, {"start", isoTime(start)}, {"frames", {ctx.frames.begin, ctx.frames.end}}};
    try {
      io::writeFileAtomic(folder / io::paths::kLastFailureRecord, failure.dump(1) + "\n");
    } catch (const std::exception&) {
    }
  }
  result.seconds = std::chrono::duration<double>(std::chrono::system_clock::now() - start).count();
  return result;
}

std::filesystem::path StageContext::input(const std::filesystem::path& rel) const {
  const auto inWorkspace = root / rel;
  if (std::filesystem::exists(inWorkspace) || !sequence) return inWorkspace;
  return sequence->folder / rel;
}

}  // namespace hocap::pipeline

namespace hocap::pipeline {

std::unique_ptr<Stage> makeStage(const std::string& name) {
  const auto* info = stageInfo(name);
  return info && info->make ? info->make() : nullptr;
}

std::string Stage::folder() const {
  const auto* info = stageInfo(name());
  return info ? std::string(info->folder) : name();
}

std::string Stage::recordFolder() const {
  const auto* info = stageInfo(name());
  return info && info->folder == folder() ? std::string(info->record_folder) : folder();
}

std::filesystem::path defaultCacheDir() {
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::filesystem::path(x) / "hocap-studio";
  if (const char* h = std::getenv("HOME"); h && *h) return std::filesystem::path(h) / ".cache" / "hocap-studio";
  return std::filesystem::temp_directory_path() / "hocap-studio";
}

}  // namespace hocap::pipeline
