#pragma once
// Undo and redo for every edit an annotator makes, each kept as the set of files it changed,
// before and after: prompts.json, constraints.json, a mask PNG, the result files of a range
// re-run. The contents go to processed/studio/history/<id>/{before,after}/ and the list to
// history.json, both written atomically at every step, so undo still works after a crash or a
// reopen, and nothing is ever restored half.
//
// history.json may come with a recording someone else wrote: every path it names must lie
// inside <root>/processed/ (links followed), or be one of the annotation files the labels stage
// writes beside it (<serial>/label_XXXXXX.npz, the root poses_*.npy), and every id must be a
// sane folder name, or the history is refused as a whole and undo/redo say why instead of
// touching any file.
#include <filesystem>
#include <string>
#include <vector>
#include "io/layout_paths.h"

namespace hocap::review {

class EditHistory {
 public:
  // `root`: the folder the edited paths are relative to (the sequence, or its workspace).
  explicit EditHistory(std::filesystem::path root, int limit = 200);

  // Reads history.json; a malformed one is set aside (history.json.bad) with a line in
  // `problems`, and the history starts empty: the edited files themselves are untouched. One
  // that names a file outside processed/ (or an id that is no folder name) is set aside the same
  // way, and undo/redo then throw FormatError naming history.json until a new step is made.
  void load(std::vector<std::string>* problems = nullptr);

  // Captures the current state of `files` (relative to root) before an edit; returns its id.
  // Throws FormatError naming history.json for a file outside processed/ (the history keeps
  // only those: a step naming others could not be read back).
  int begin(const std::string& description, const std::vector<std::filesystem::path>& files);
  // Captures their state after the edit and makes it the newest undo step (the redo steps
  // beyond it are dropped). `alsoChanged`: files the edit made that were not known at begin
  // (a first run's outputs); undo removes them.
  void commit(int id, const std::vector<std::filesystem::path>& alsoChanged = {});
  // Forgets a begun edit (a failed or cancelled run: its files were not changed).
  void abort(int id);

  // True as well while a refused history stands, so that Undo/Redo say why.
  bool canUndo() const { return position_ > 0 || !refusal_.empty(); }
  bool canRedo() const { return position_ < static_cast<int>(edits_.size()) || !refusal_.empty(); }
  std::string undoText() const;  // the description of the step undo would take back
  std::string redoText() const;
  // Puts the files back as they were before (undo) or after (redo) the step; returns them.
  // Every path is checked (and every needed copy found) before the first file changes.
  std::vector<std::filesystem::path> undo();
  std::vector<std::filesystem::path> redo();
  int size() const { return static_cast<int>(edits_.size()); }
  int position() const { return position_; }
  std::filesystem::path folder() const { return root_ / io::paths::kHistoryFolder; }
  // Ids name folders under folder(): positive and at most this.
  static constexpr int kMaxEditId = 1'000'000'000;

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
  struct Place {
    std::filesystem::path live, copy;  // the recording's file, its copy in the history
  };
  std::filesystem::path historyFile() const { return folder() / "history.json"; }
  void checkFolder() const;
  void checkId(int id) const;
  Place place(int id, const char* side, const std::filesystem::path& path) const;
  void checkEdit(const Edit& e) const;
  void capture(Edit& e, const char* side, bool FileState::*exists);
  void restore(const Edit& e, const char* side, bool FileState::*exists) const;
  void throwIfRefused() const;
  void save() const;
  Edit* find(int id);

  std::filesystem::path root_;
  int limit_;
  int nextId_ = 1;
  int position_ = 0;          // edits_[0, position_) are applied
  std::vector<Edit> edits_;   // committed steps, oldest first
  std::vector<Edit> pending_; // begun, not yet committed
  std::string refusal_;       // why the history.json read at load was refused; empty: it was not
};

}  // namespace hocap::review
