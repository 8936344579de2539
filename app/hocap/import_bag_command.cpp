// `hocap import-bag BAG --out DIR --calibration DIR`: a ROS 1 bag of the capture rig to a
// synchronised HO-Cap recording (core/capture). Ctrl+C stops at a checkpoint; the same command
// resumes.
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "capture/bag_import.h"
#include "capture/bag_reader.h"
#include "capture/stream_sync.h"
#include "commands.h"
#include "io/format_error.h"
#include "progress_bar.h"

namespace hocap::cli {
namespace {

std::atomic<bool> gInterrupted{false};
// A first Ctrl+C stops at the next checkpoint; a second one ends the process at once.
extern "C" void onInterrupt(int sig) {
  gInterrupted = true;
  std::signal(sig, SIG_DFL);  // async-signal-safe (POSIX)
}

struct ImportArgs {
  std::string bag, out, calibration, topics, subject = "subject_1", name, objects, hands = "both", task;
  double toleranceMs = 0;
  bool keepGaps = false, json = false, list = false;
  int threads = 0;
};

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

void printSummary(const capture::BagImportResult& r) {
  const auto& s = r.summary;
  std::fprintf(stderr, "synchronised %d frames at %.3f fps from %.2f s of bag; master %s; %zu frame sets dropped\n", r.num_frames,
               s.value("fps", 0.0), r.bag_seconds, s.value("master", "").c_str(), s.value("dropped", std::size_t{0}));
  std::fprintf(stderr, "  %-48s %5s %5s %7s %6s %6s %6s %5s  %s\n", "stream", "msgs", "tol", "matched", "missing", "reused", "unused", "dupl",
               "offset mean / max |ms|");
  for (const auto& st : s["streams"])
    std::fprintf(stderr, "  %-48s %5zu %5.1f %7zu %6zu %6zu %6zu %5zu  %+6.2f / %5.2f\n", st["topic"].get<std::string>().c_str(),
                 st["messages"].get<std::size_t>(), st["tolerance_ms"].get<double>(), st["matched"].get<std::size_t>(),
                 st["missing"].get<std::size_t>(), st["reused"].get<std::size_t>(), st["unused"].get<std::size_t>(),
                 st["repeated_stamps"].get<std::size_t>(), st["offset_mean_ms"].get<double>(), st["offset_max_abs_ms"].get<double>());
  if (s.contains("pose"))
    std::fprintf(stderr, "  head poses %s: interpolated to the PV times; %zu frames out of reach\n",
                 s["pose"]["topic"].get<std::string>().c_str(), s["pose"]["frames_without"].get<std::size_t>());
  for (const auto& n : r.notes) std::fprintf(stderr, "  note: %s\n", n.c_str());
}

// --list: what the bag holds, to write a topic map from.
int listTopics(const ImportArgs& a) {
  const capture::BagReader bag(a.bag);
  nlohmann::json topics = nlohmann::json::array();
  for (const auto& t : bag.topics()) {
    std::vector<std::int64_t> stamps;
    for (const auto& s : bag.stamps(t.topic)) stamps.push_back(s.stamp_ns ? s.stamp_ns : s.record_ns);
    const auto period = capture::medianPeriod(stamps);
    topics.push_back({{"topic", t.topic}, {"datatype", t.datatype}, {"messages", t.messages}, {"rate_hz", period > 0 ? 1e9 / static_cast<double>(period) : 0.0}});
  }
  if (a.json) {
    std::cout << nlohmann::json{{"bag", a.bag}, {"seconds", bag.durationSeconds()}, {"topics", topics}}.dump(2) << "\n";
    return 0;
  }
  std::printf("%s: %.2f s\n", a.bag.c_str(), bag.durationSeconds());
  for (const auto& t : topics)
    std::printf("  %-56s %-30s %6zu msgs %7.2f Hz\n", t["topic"].get<std::string>().c_str(), t["datatype"].get<std::string>().c_str(),
                t["messages"].get<std::size_t>(), t["rate_hz"].get<double>());
  return 0;
}

int runImport(const ImportArgs& a) {
  if (a.list) return listTopics(a);
  if (a.out.empty() || a.calibration.empty()) {
    std::cerr << "hocap import-bag: --out and --calibration are required (or --list to see the bag's topics)\n";
    return 2;
  }
  if (!std::isfinite(a.toleranceMs)) {
    std::cerr << "hocap import-bag: --tolerance-ms must be a number of milliseconds\n";
    return 2;
  }
  capture::BagImportOptions o;
  o.bag = a.bag;
  o.out = a.out;
  o.calibration = a.calibration;
  if (!a.topics.empty()) o.topic_map = a.topics;
  o.tolerance_ms = a.toleranceMs;
  o.keep_gaps = a.keepGaps;
  o.subject = a.subject;
  o.sequence_name = a.name;
  o.objects = splitList(a.objects);
  o.mano_sides.clear();
  if (a.hands != "left") o.mano_sides.push_back("right");
  if (a.hands != "right") o.mano_sides.push_back("left");
  o.task_id = a.task;
  o.threads = a.threads;
  ProgressBar bar("import-bag", "frames");
  o.progress = [&](int d, int t, const std::string& what) { bar.update(d, t, what); };
  o.cancel = &gInterrupted;
  // Ctrl+C stops at a checkpoint while the import runs, and only then.
  struct InterruptScope {
    InterruptScope() { std::signal(SIGINT, onInterrupt), std::signal(SIGTERM, onInterrupt); }
    ~InterruptScope() { std::signal(SIGINT, SIG_DFL), std::signal(SIGTERM, SIG_DFL); }
  };
  const auto r = [&] {
    const InterruptScope scope;
    return capture::importBag(o);
  }();
  printSummary(r);
  const double ratio = r.bag_seconds > 0 ? r.seconds / r.bag_seconds : 0;
  if (a.json) {
    nlohmann::json j = r.summary;
    j["sequence"] = r.sequence.string();
    j["frames_written"] = r.frames_written;
    j["resumed"] = r.resumed;
    j["finished"] = !r.cancelled;
    j["seconds"] = r.seconds;
    j["real_time_ratio"] = ratio;
    std::cout << j.dump(2) << "\n";
  }
  if (r.cancelled) {
    std::cerr << "hocap import-bag: interrupted after " << r.frames_written << " frames; " << r.sequence.string()
              << " is not finished (no meta.yaml). Run the same command again to resume.\n";
    return 1;
  }
  std::fprintf(stderr, "wrote %s: %d frames in %.2f s, %.2fx the bag's %.2f s%s\n", r.sequence.string().c_str(), r.num_frames, r.seconds, ratio,
               r.bag_seconds, r.resumed ? " (resumed)" : "");
  if (!a.json) std::cout << r.sequence.string() << "\n";
  return 0;
}

}  // namespace

CommandRunner addImportBagCommand(CLI::App& app) {
  auto a = std::make_shared<ImportArgs>();
  auto* cmd = app.add_subcommand("import-bag", "Turn a ROS 1 bag of the capture rig into a synchronised HO-Cap recording");
  cmd->add_option("bag", a->bag, "the .bag file")->required();
  cmd->add_option("--out", a->out, "dataset root: writes <out>/<subject>/<date>/ and <out>/calibration/ (required)");
  cmd->add_option("--calibration", a->calibration, "calibration folder of the rig: intrinsics/, extrinsics/, mano/ (required)");
  cmd->add_flag("--list", a->list, "only list the bag's topics with their types, counts and rates");
  cmd->add_option("--topics", a->topics, "YAML topic map (default: realsense2_camera names; see the README)");
  cmd->add_option("--tolerance-ms", a->toleranceMs, "largest stamp offset to the master frame (default: half a frame period)")
      ->check(CLI::Range(0.001, 1e6));
  cmd->add_flag("--keep-gaps", a->keepGaps, "keep frames missing a stream (the gap is listed in processed/import/sync.json)");
  cmd->add_option("--subject", a->subject, "subject folder and meta subject_id (default subject_1)");
  cmd->add_option("--name", a->name, "recording folder name (default: the first frame's UTC time, YYYYMMDD_HHMMSS)");
  cmd->add_option("--objects", a->objects, "object ids on the table, comma separated (meta object_ids)");
  cmd->add_option("--hands", a->hands, "right, left or both (meta mano_sides)")->check(CLI::IsMember({"right", "left", "both"}));
  cmd->add_option("--task", a->task, "meta task_id");
  cmd->add_option("--threads", a->threads, "encoder threads (default: all cores)")->check(CLI::Range(1, 256));
  cmd->add_flag("--json", a->json, "print the synchronisation summary as one JSON document on stdout");
  return [a] {
    try {
      return runImport(*a);
    } catch (const capture::BagError& e) {
      std::cerr << "hocap import-bag: " << e.what() << "\n";
      return 2;
    } catch (const io::FormatError& e) {
      std::cerr << "hocap import-bag: " << e.what() << "\n";
      return 2;
    } catch (const std::exception& e) {
      std::cerr << "hocap import-bag: " << e.what() << "\n";
      return 1;
    }
  };
}

}  // namespace hocap::cli
