// `hocap synth --out DIR ...`: a synthetic recording in the HO-Cap layout with ground truth and
// simulated detector outputs; the ground for tests, benchmarks and the demo.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "commands.h"
#include "progress_bar.h"
#include "io/format_error.h"
#include "synth/synth_world.h"

namespace hocap::cli {
namespace {

struct SynthArgs {
  std::string out;
  int frames = 60;
  int objects = 2;
  std::string hands = "both";
  std::uint64_t seed = 1;
  std::string noise = "realistic";
  std::string badStretch;
  std::string hardCase = "none";
  int threads = 0;
  bool json = false;
};

int runSynth(const SynthArgs& a) {
  synth::SynthOptions o;
  o.out = a.out;
  o.frames = a.frames;
  o.objects = a.objects;
  o.right = a.hands == "right" || a.hands == "both";
  o.left = a.hands == "left" || a.hands == "both";
  o.seed = a.seed;
  o.realistic = a.noise == "realistic";
  o.hard_case = synth::parseHardCase(a.hardCase);  // the option's check already allows only the names
  o.threads = a.threads > 0 ? a.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (!a.badStretch.empty()) {
    int first = 0, last = 0;
    if (std::sscanf(a.badStretch.c_str(), "%d:%d", &first, &last) != 2 || first < 0 || last <= first) {
      std::cerr << "hocap synth: --bad-stretch must be A:B with 0 <= A < B (half-open), got '" << a.badStretch << "'\n";
      return 2;
    }
    o.bad_stretch = std::make_pair(first, last);
  }
  ProgressBar bar("synth", "frames");
  const auto result = synth::generateSynthetic(o, [&](int d, int t) { bar.update(d, t); });
  if (a.json) {
    std::cout << nlohmann::json{{"sequence", result.sequence.string()}, {"root", a.out}, {"frames", a.frames}, {"seconds", result.seconds}}.dump(2) << "\n";
  } else {
    std::cout << "wrote " << result.sequence.string() << " (" << a.frames << " frames, " << a.objects << " objects, hands " << a.hands
              << ") in " << result.seconds << " s\n";
  }
  return 0;
}

}  // namespace

CommandRunner addSynthCommand(CLI::App& app) {
  auto a = std::make_shared<SynthArgs>();
  auto* cmd = app.add_subcommand("synth", "Write a synthetic HO-Cap recording with ground truth and simulated detectors");
  cmd->add_option("--out", a->out, "dataset root to write (calibration/, models/, subject_1/<date>/ ...)")->required();
  cmd->add_option("--frames", a->frames, "number of frames (30 fps)")->check(CLI::Range(1, 100000));
  cmd->add_option("--objects", a->objects, "objects on the table, 1 to 4")->check(CLI::Range(1, 4));
  cmd->add_option("--hands", a->hands, "right, left or both")->check(CLI::IsMember({"right", "left", "both"}));
  cmd->add_option("--seed", a->seed, "same seed, same bytes");
  cmd->add_option("--noise", a->noise, "realistic (RealSense-like depth and colour noise) or clean")->check(CLI::IsMember({"clean", "realistic"}));
  cmd->add_option("--bad-stretch", a->badStretch, "A:B frames where the simulated detectors fail badly");
  cmd->add_option("--hard-case", a->hardCase,
                  "object 0 made hard to track: fast-turn (tumbles while carried, up to 8 deg/frame), thin (an 8 mm plate), "
                  "occluded (a hand-sized plate hides it for a third of its carry), leave-view (carried out of every view and back)")
      ->check(CLI::IsMember({"none", "fast-turn", "thin", "occluded", "leave-view"}));
  cmd->add_option("--threads", a->threads, "worker threads (default: all cores); output does not depend on it");
  cmd->add_flag("--json", a->json, "print one JSON document on stdout");
  return [a] {
    try {
      return runSynth(*a);
    } catch (const io::FormatError& e) {
      std::cerr << "hocap synth: " << e.what() << "\n";
      return 2;
    } catch (const std::invalid_argument& e) {
      std::cerr << "hocap synth: " << e.what() << "\n";
      return 2;
    }
  };
}

}  // namespace hocap::cli
