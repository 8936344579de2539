#include "bench_import_bag.h"

#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <thread>

#include "bench_entry.h"
#include "capture/bag_import.h"
#include "capture/rig_bag.h"
#include "io/layout_paths.h"

namespace hocap::cli {
namespace {

namespace fs = std::filesystem;

struct Timed {
  double ratio = 0;  // import seconds per second of recording
  double seconds = 0;
  int frames = 0;
  double bag_seconds = 0;
};

Timed timeImport(const fs::path& bag, const fs::path& calib, const fs::path& out, int threads, bool script) {
  fs::remove_all(out);
  capture::BagImportOptions o;
  o.bag = bag;
  o.out = out;
  o.calibration = calib;
  o.threads = threads;
  o.script_encoders = script;
  const auto r = capture::importBag(o);
  return {r.bag_seconds > 0 ? r.seconds / r.bag_seconds : 0.0, r.seconds, r.num_frames, r.bag_seconds};
}

}  // namespace

std::vector<nlohmann::json> benchImportBag() {
  const fs::path dir = fs::temp_directory_path() / ("hocap-bench-bag-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<nlohmann::json> out;
  try {
    for (const bool compressed : {true, false}) {
      // The paper's rig at full size: 8 RealSense 640x480 colour + depth at 30 Hz, the HoloLens
      // PV (JPEG, 1280x720) at 15 Hz and its head poses at 60 Hz, 2 s.
      capture::RigBagSpec spec;
      spec.bag = dir / (compressed ? "compressed.bag" : "raw.bag");
      spec.calibration = dir / io::paths::kCalibration;
      spec.seconds = 2.0;
      spec.compressed_color = compressed;
      std::cerr << "bench import-bag: recording " << spec.bag.filename().string() << "\n";
      const auto truth = capture::writeRigBag(spec);
      // A recorded bag is on disk before anyone imports it: flush it now, or the import's first
      // checkpoint (syncfs) would pay for writing the bag too.
      ::sync();
      const double mb = static_cast<double>(fs::file_size(spec.bag)) / 1e6;
      const Timed ours = timeImport(spec.bag, spec.calibration, dir / "ours", cores, false);
      const Timed base = timeImport(spec.bag, spec.calibration, dir / "base", 1, true);
      const std::string name = compressed ? "import-bag-compressed" : "import-bag-raw";
      out.push_back(benchEntry(name, "s per s of recording", ours.ratio, "1 encoder thread, colour decoded and re-encoded, depth by OpenCV imwrite (a cv_bridge script)",
                               base.ratio,
                               std::to_string(ours.frames) + " frames of 8 RealSense " + (compressed ? "JPEG" : "raw bgr8") +
                                   " colour + 16UC1 depth, HoloLens PV 15 Hz, poses 60 Hz; bag " + fixed(mb, 0) + " MB (in the page cache); " +
                                   std::to_string(cores) + " cores: " + fixed(ours.seconds) + " s for " +
                                   fixed(ours.bag_seconds) + " s of recording (" +
                                   (ours.ratio < 1 ? "faster than real time" : "slower than real time") + "); baseline " + fixed(base.seconds) + " s"));
      fs::remove(spec.bag);
    }
  } catch (...) {
    fs::remove_all(dir);
    throw;
  }
  fs::remove_all(dir);
  return out;
}

}  // namespace hocap::cli
