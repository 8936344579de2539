#include "review/studio_session.h"

#include <algorithm>
#include <opencv2/core.hpp>

#include "io/atomic_write.h"
#include "io/format_error.h"
#include "io/image_io.h"
#include "io/safe_path.h"
#include "io/yaml_fields.h"
#include "pipeline/runner.h"
#include "io/layout_paths.h"

namespace hocap::review {
namespace fs = std::filesystem;
namespace {

constexpr const char* kPromptsFile = io::paths::kPromptsFile;
constexpr const char* kSessionFile = io::paths::kSessionFile;

// The files a stage's last run wrote, from its run.json ("outputs"), plus the record itself.
// Only files inside the recording: an undo step restores or removes what it captured, so a
// record naming /etc/passwd must not make it capture that.
std::vector<fs::path> lastOutputs(const fs::path& root, const fs::path& runJson) {
  std::vector<fs::path> out{runJson, runJson.parent_path() / io::paths::kQualityRecord};
  if (!fs::exists(runJson)) return out;
  try {
    const nlohmann::json j = io::loadJsonFile(runJson);
    if (!j.is_object() || !j.contains("outputs") || !j["outputs"].is_array()) return out;
    for (const auto& p : j["outputs"]) {
      if (!p.is_string()) continue;
      const fs::path path = p.get<std::string>();
      if (io::isInside(root, path.is_absolute() ? path : root / path)) out.push_back(path);
    }
  } catch (const io::FormatError&) {
    // An unreadable record: its outputs are not known, the run.json itself is still captured.
  }
  return out;
}

// The window reads these keys back with value(key, default), which throws on another type
// (an uncaught exception in a slot aborts the window): a key of the wrong type is dropped and
// said, and its default is used.
void dropMistypedKeys(nlohmann::json& state, const fs::path& file, std::vector<std::string>& problems) {
  for (const char* key : {"frame", "object", "hand"}) {
    if (!state.contains(key)) continue;
    try {
      io::jsonIntValue(state[key], key, file);
    } catch (const io::FormatError& e) {
      problems.push_back(file.string() + ": " + e.detail() + "; not restored");
      state.erase(key);
    }
  }
  if (state.contains("mode") && !state["mode"].is_string()) {
    problems.push_back(file.string() + ": mode is not a text; not restored");
    state.erase("mode");
  }
}

}  // namespace

StudioSession::StudioSession(const io::Sequence& seq, fs::path root) : seq_(seq), root_(std::move(root)), history_(root_) {
  history_.load(&problems_);
  reload();
  if (fs::exists(root_ / kSessionFile)) {
    // Bounded like every JSON file: 100,000 nested brackets would overflow the stack in the
    // autosave's dump().
    try {
      state_ = io::loadJsonFile(root_ / kSessionFile);
      if (!state_.is_object()) throw io::FormatError(root_ / kSessionFile, "not a JSON object");
      dropMistypedKeys(state_, root_ / kSessionFile, problems_);
    } catch (const io::FormatError& e) {
      problems_.push_back((root_ / kSessionFile).string() + ": unreadable review state (" + e.detail() + "), starting fresh");
      state_ = nlohmann::json::object();
    }
  }
}

void StudioSession::reload() {
  try {
    prompts_ = pipeline::PromptSet::read(root_ / kPromptsFile, seq_.numFrames());
  } catch (const io::FormatError& e) {
    problems_.push_back(e.what());
    broken_.push_back(root_ / kPromptsFile);
    prompts_ = {};
  }
  try {
    constraints_ = pipeline::readConstraints(root_ / pipeline::kConstraintsFile, seq_.numFrames());
  } catch (const io::FormatError& e) {
    problems_.push_back(e.what());
    broken_.push_back(root_ / pipeline::kConstraintsFile);
    constraints_ = {};
  }
}

void StudioSession::setAsideBroken(const fs::path& file) {
  const auto it = std::find(broken_.begin(), broken_.end(), file);
  if (it == broken_.end()) return;
  std::error_code ec;
  fs::rename(file, fs::path(file.string() + ".bad"), ec);
  broken_.erase(it);
}

fs::path StudioSession::rel(const fs::path& p) const { return p.is_absolute() ? p.lexically_relative(root_) : p; }

void StudioSession::editPrompts(const std::string& description, const std::function<void(pipeline::PromptSet&)>& change) {
  pipeline::PromptSet next = prompts_;
  change(next);
  if (next == prompts_) return;
  setAsideBroken(root_ / kPromptsFile);
  const int id = history_.begin(description, {kPromptsFile});
  try {
    next.write(root_ / kPromptsFile);
  } catch (...) {
    history_.abort(id);
    throw;
  }
  history_.commit(id);
  prompts_ = std::move(next);
}

void StudioSession::editConstraints(const std::string& description, const std::function<void(pipeline::Constraints&)>& change) {
  pipeline::Constraints next = constraints_;
  change(next);
  if (pipeline::constraintsJson(next) == pipeline::constraintsJson(constraints_)) return;  // no step for no change
  setAsideBroken(root_ / pipeline::kConstraintsFile);
  const int id = history_.begin(description, {pipeline::kConstraintsFile});
  try {
    pipeline::writeConstraints(root_ / pipeline::kConstraintsFile, next);
  } catch (...) {
    history_.abort(id);
    throw;
  }
  history_.commit(id);
  constraints_ = std::move(next);
}

void StudioSession::editMask(const std::string& description, const fs::path& maskFile, const cv::Mat& labels) {
  const int id = history_.begin(description, {rel(maskFile)});
  try {
    io::writeMaskPng(maskFile, labels);
  } catch (...) {
    history_.abort(id);
    throw;
  }
  history_.commit(id);
}

std::vector<fs::path> StudioSession::stageFiles(const std::vector<std::string>& stages) const {
  std::vector<fs::path> out;
  for (const auto& stage : stages) {
    const auto s = pipeline::makeStage(stage);
    if (!s) continue;
    for (const auto& p : lastOutputs(root_, root_ / io::paths::kProcessed / s->recordFolder() / io::paths::kRunRecord)) out.push_back(rel(p));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

int StudioSession::beginStageRun(const std::vector<std::string>& stages, const std::string& description) {
  return history_.begin(description, stageFiles(stages));
}

void StudioSession::finishStageRun(int token, const std::vector<std::string>& stages, bool committed) {
  if (committed) history_.commit(token, stageFiles(stages));
  else history_.abort(token);
}

std::vector<fs::path> StudioSession::undo() {
  auto files = history_.undo();
  reload();
  return files;
}

std::vector<fs::path> StudioSession::redo() {
  auto files = history_.redo();
  reload();
  return files;
}

void StudioSession::autosave() const {
  fs::create_directories(studioDir());
  io::writeFileAtomic(root_ / kSessionFile, state_.dump(1) + "\n");
}

}  // namespace hocap::review
