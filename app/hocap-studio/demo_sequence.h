#pragma once
// The built-in demo: a synthetic recording (`hocap synth --frames 60 --objects 2 --hands both
// --seed 1`, the same as packaging/demo.sh) with every pipeline stage run on it, cached in
// $HOCAP_DEMO_DIR or ~/.cache/hocap-studio/demo so only the first start pays for it.
#include <atomic>
#include <filesystem>
#include <functional>
#include <string>

namespace hocap::studio {

std::filesystem::path demoCacheDir();
// The cached demo sequence folder if it is complete (synthetic truth and pipeline results).
std::filesystem::path cachedDemoSequence();
// Makes what is missing; progress(done, total, what). Throws std::runtime_error on failure or cancel.
std::filesystem::path makeDemoSequence(const std::function<void(int, int, const std::string&)>& progress, const std::atomic<bool>& cancel);

}  // namespace hocap::studio
