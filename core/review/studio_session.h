#pragma once
// What an annotator changes in a sequence, in one place: the prompts, the manual fixes held as
// constraints, the masks painted by hand, range re-runs of stages, with undo and redo over all
// of them, and the review state (frame, object, view) autosaved. The GUI and a test drive the
// same object; the files it writes are those of the contracts (processed/studio/prompts.json,
// processed/studio/constraints.json, the mask folders, the stages' own results), so `hocap run`
// after a GUI session sees exactly what the GUI saw.
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/sequence.h"
#include "pipeline/constraints.h"
#include "review/edit_history.h"
#include "pipeline/prompt_set.h"
#include "io/layout_paths.h"

namespace cv {
class Mat;
}

namespace hocap::review {

class StudioSession {
 public:
  // `root`: where <seq>/ outputs go (the sequence folder or a workspace). Unreadable files are
  // listed in problems() and left where they are; editing starts from empty then, and the
  // first save sets the broken file aside (.bad) rather than losing it silently.
  StudioSession(const io::Sequence& seq, std::filesystem::path root);

  const io::Sequence& sequence() const { return seq_; }
  const std::filesystem::path& root() const { return root_; }
  std::filesystem::path studioDir() const { return root_ / io::paths::kStudioFolder; }
  const std::vector<std::string>& problems() const { return problems_; }

  const pipeline::PromptSet& prompts() const { return prompts_; }
  const pipeline::Constraints& constraints() const { return constraints_; }

  // Each edit is one undo step, written to its file at once (atomically).
  void editPrompts(const std::string& description, const std::function<void(pipeline::PromptSet&)>& change);
  void editConstraints(const std::string& description, const std::function<void(pipeline::Constraints&)>& change);
  // A hand-painted label image (0 background, k+1 object k) replacing `maskFile`.
  void editMask(const std::string& description, const std::filesystem::path& maskFile, const cv::Mat& labels);

  // A run of stages as one undo step: begin before it (the files their last runs wrote are
  // captured), then finish with whether any stage committed (the files they wrote now are
  // captured; a run that committed nothing, failed or cancelled, leaves no step).
  int beginStageRun(const std::vector<std::string>& stages, const std::string& description);
  void finishStageRun(int token, const std::vector<std::string>& stages, bool committed);

  bool canUndo() const { return history_.canUndo(); }
  bool canRedo() const { return history_.canRedo(); }
  std::string undoText() const { return history_.undoText(); }
  std::string redoText() const { return history_.redoText(); }
  // Returns the files put back (the GUI reloads what it shows from them).
  std::vector<std::filesystem::path> undo();
  std::vector<std::filesystem::path> redo();
  const EditHistory& history() const { return history_; }

  // The review state the GUI keeps between sessions (frame, object, view, selection...).
  nlohmann::json& state() { return state_; }
  const nlohmann::json& state() const { return state_; }
  // Writes processed/studio/session.json atomically (the autosave).
  void autosave() const;

 private:
  void reload();  // prompts and constraints from their files, after undo/redo
  std::vector<std::filesystem::path> stageFiles(const std::vector<std::string>& stages) const;
  std::filesystem::path rel(const std::filesystem::path& p) const;
  void setAsideBroken(const std::filesystem::path& file);

  const io::Sequence& seq_;
  std::filesystem::path root_;
  pipeline::PromptSet prompts_;
  pipeline::Constraints constraints_;
  EditHistory history_;
  nlohmann::json state_ = nlohmann::json::object();
  std::vector<std::string> problems_;
  std::vector<std::filesystem::path> broken_;  // unreadable files, set aside at the first save
};

}  // namespace hocap::review
