#pragma once
// `hocap synth`: writes a synthetic recording as a HO-Cap dataset root (calibration, models,
// mano_models with the stand-in hand, subject_1/<date>/ with nine feeds), its ground truth in
// <seq>/ground_truth/, and the simulated detector outputs where the reference scripts put
// theirs (processed/...). Deterministic for a seed, whatever the thread count.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "synth/scene_script.h"
#include "synth/sensor_noise.h"
#include "synth/simulated_detectors.h"

namespace hocap::synth {

struct SynthOptions {
  std::filesystem::path out;  // the dataset root
  int frames = 60;
  int objects = 2;            // 1 to 4
  bool right = true;
  bool left = true;
  std::uint64_t seed = 1;
  bool realistic = true;      // false: --noise clean
  std::optional<std::pair<int, int>> bad_stretch;  // [A, B): detectors fail badly there
  HardCase hard_case = HardCase::None;             // see scene_script.h
  int threads = 2;
  NoiseModel noise;
  DetectorModel detectors;
};

struct SynthResult {
  std::filesystem::path sequence;  // <root>/subject_1/<date>
  double seconds = 0;
};

// progress(done, total) is called from worker threads; `cancel` stops at the next frame.
SynthResult generateSynthetic(const SynthOptions& options, const std::function<void(int, int)>& progress = {},
                              const std::atomic<bool>* cancel = nullptr);

// The sequence folder name for a seed, YYYYMMDD_HHMMSS like HO-Cap's.
std::string sequenceNameForSeed(std::uint64_t seed);

}  // namespace hocap::synth
