#include "demo_sequence.h"

#include <cstdlib>
#include <stdexcept>
#include <thread>

#include "io/atomic_write.h"
#include "io/sequence.h"
#include "pipeline/pipeline_job.h"
#include "pipeline/run_request.h"
#include "synth/synth_world.h"
#include "io/layout_paths.h"

namespace fs = std::filesystem;

namespace hocap::studio {

namespace {

fs::path firstSequence(const fs::path& root) {
  const auto subject = root / "subject_1";
  if (!fs::is_directory(subject)) return {};
  for (const auto& e : fs::directory_iterator(subject))
    if (e.is_directory() && fs::exists(e.path() / "meta.yaml")) return e.path();
  return {};
}

bool hasTruth(const fs::path& seq) { return !seq.empty() && fs::exists(seq / io::paths::kTruthFile); }
// The labels stage runs last and writes its run.json only when it succeeded: every stage has run.
bool hasResults(const fs::path& seq) {
  return fs::exists(seq / io::paths::kProcessed / io::paths::kLabelsFolder / io::paths::kRunRecord) && fs::exists(seq / io::paths::kProcessed / io::paths::kJointPoseSolverFolder);
}

// The file that marks a folder as the demo's own, the only kind it ever deletes.
constexpr const char* kMarker = ".hocap-demo";

bool mayReplace(const fs::path& root) {
  return !fs::exists(root) || fs::is_empty(root) || fs::exists(root / kMarker);
}

}  // namespace

fs::path demoCacheDir() {
  if (const char* env = std::getenv("HOCAP_DEMO_DIR"); env && *env) return env;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return fs::path(xdg) / "hocap-studio" / "demo";
  if (const char* home = std::getenv("HOME"); home && *home) return fs::path(home) / ".cache" / "hocap-studio" / "demo";
  return fs::temp_directory_path() / "hocap-studio-demo";
}

fs::path cachedDemoSequence() {
  const auto seq = firstSequence(demoCacheDir());
  return hasTruth(seq) && hasResults(seq) ? seq : fs::path();
}

fs::path makeDemoSequence(const std::function<void(int, int, const std::string&)>& progress, const std::atomic<bool>& cancel) {
  const auto root = demoCacheDir();
  auto seq = firstSequence(root);
  const int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (!hasTruth(seq)) {
    if (!mayReplace(root))
      throw std::runtime_error(root.string() + " holds other files: not deleting them for the demo (set HOCAP_DEMO_DIR to an empty folder)");
    fs::remove_all(root);
    fs::create_directories(root);
    io::writeFileAtomic(root / kMarker, std::string_view("made by hocap-studio --demo; deleted and made again when incomplete\n"));
    synth::SynthOptions o;
    o.out = root;
    o.frames = 60;
    o.objects = 2;
    o.right = o.left = true;
    o.seed = 1;
    o.realistic = true;
    o.threads = threads;
    synth::generateSynthetic(o, [&](int d, int t) { progress(d, t, "making the synthetic recording"); }, &cancel);
    if (cancel) throw std::runtime_error("cancelled");
    seq = firstSequence(root);
  }
  if (hasResults(seq)) return seq;
  auto load = io::loadSequence(seq);
  if (!load.sequence) throw std::runtime_error("the demo sequence in " + root.string() + " cannot be read");
  // The demo is `hocap run SEQ` (stages `all`), on the same job a GUI run uses.
  pipeline::RunRequest request;
  request.threads = threads;
  auto prepared = pipeline::prepareRun(*load.sequence, request);
  pipeline::PipelineJob::Callbacks callbacks;
  callbacks.progress = [&](const std::string& name, int d, int t, const std::string& what) { progress(d, t, name + ": " + what); };
  std::string failure;
  callbacks.stageChanged = [&](const pipeline::StageStatus& st) {
    if (st.state == pipeline::StageState::Failed && failure.empty()) failure = st.stage + " failed on the demo sequence: " + st.result.error;
  };
  pipeline::PipelineJob job(prepared.stages, std::move(prepared.context), callbacks);
  job.start();
  // The caller's cancel flag reaches the job's own: a cancelled demo stops at the next frame.
  while (!job.wait(std::chrono::milliseconds(100)))
    if (cancel) job.cancel();
  if (cancel) throw std::runtime_error("cancelled");
  if (!failure.empty()) throw std::runtime_error(failure);
  return seq;
}

}  // namespace hocap::studio
