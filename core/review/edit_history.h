#pragma once
// Undo and redo for every edit an annotator makes, each kept as the set of files it changed,
// before and after: prompts.json, constraints.json, a mask PNG, the result files of a range
// re-run. The contents go to processed/studio/history/<id>/{before,after}/ and the list to
// history.json, both written atomically at every step, so undo still works after a crash or a
// reopen, and nothing is ever restored half.
#include <filesystem>
#include <string>
#include <vector>

namespace hocap::review {

class EditHistory {
 public:
  // `root`: the folder the edited paths are relative to (the sequence, or its workspace).
  explicit EditHistory(std::filesystem::path root, int limit = 200);

  // Reads history.json; a malformed one is set aside (history.json.bad) with a line in
  // `problems`, and the history starts empty: the edited files themselves are untouched.
  void load(std::vector<std::string>* problems = nullptr);

  // Captures the current state of `files` (relative to root) before an edit; returns its id.
  int begin(const std::string& description, const std::vector<std::filesystem::path>& files);
  // Captures their state after the edit and makes it the newest undo step (the redo steps
  // beyond it are dropped). `alsoChanged`: files the edit made that were not known at begin
  // (a first run's outputs); undo removes them.
  void commit(int id, const std::vector<std::filesystem::path>& alsoChanged = {});
  // Forgets a begun edit (a failed or cancelled run: its files were not changed).
  void abort(int id);

  bool canUndo() const { return position_ > 0; }
  bool canRedo() const { return position_ < static_cast<int>(edits_.size()); }
  std::string undoText() const;  // the description of the step undo would take back
  std::string redoText() const;
  // Puts the files back as they were before (undo) or after (redo) the step; returns them.
  std::vector<std::filesystem::path> undo();
  std::vector<std::filesystem::path> redo();
  int size() const { return static_cast<int>(edits_.size()); }
  int position() const { return position_; }
  std::filesystem::path folder() const { return root_ / "processed/studio/history"; }

 private:
  struct FileState {
    std::filesystem::path path;  // relative to root
    bool before = false, after = false;  // whether the file existed
  };
  struct Edit {
    int id = 0;
    std::string description;
    std::vector<FileState> files;
    bool committed = false;
  };
  void capture(Edit& e, const char* side, bool FileState::*exists);
  void restore(const Edit& e, const char* side, bool FileState::*exists) const;
  void save() const;
  Edit* find(int id);

  std::filesystem::path root_;
  int limit_;
  int nextId_ = 1;
  int position_ = 0;          // edits_[0, position_) are applied
  std::vector<Edit> edits_;   // committed steps, oldest first
  std::vector<Edit> pending_; // begun, not yet committed
};

}  // namespace hocap::review
