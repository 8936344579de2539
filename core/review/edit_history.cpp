#include "review/edit_history.h"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/atomic_write.h"
#include "io/format_error.h"
#include "io/safe_path.h"
#include "io/yaml_fields.h"
#include "io/layout_paths.h"

namespace hocap::review {
namespace fs = std::filesystem;
namespace {

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void copyAtomic(const fs::path& from, const fs::path& to) {
  fs::create_directories(to.parent_path());
  io::writeFileAtomic(to, readAll(from));
}

void setAside(const fs::path& file) {
  std::error_code ec;
  fs::rename(file, fs::path(file.string() + ".bad"), ec);
}

// The labels stage writes beside processed/: <serial>/label_XXXXXX.npz and the root poses_*.npy.
// A run of it in the window is one undo step too, so these names (and only these) are restored
// outside processed/.
bool isAnnotationFile(const fs::path& path) {
  const std::vector<fs::path> parts(path.begin(), path.end());
  if (path.is_absolute() || parts.empty() || parts.size() > 2) return false;
  const std::string name = parts.back().string();
  if (parts.size() == 1) return name == io::paths::kPosesO || name == io::paths::kPosesM || name == io::paths::kPosesPv;
  const bool digits = name.size() == 16 && name.starts_with("label_") && name.ends_with(".npz") &&
                      std::all_of(name.begin() + 6, name.begin() + 12, [](char c) { return c >= '0' && c <= '9'; });
  return digits && io::pathComponentProblem(parts.front().string()).empty() && parts.front() != io::paths::kProcessed;
}

// A refusal of the history as a whole (a path or an id), told apart from a malformed file.
struct Refused : io::FormatError {
  using io::FormatError::FormatError;
};

}  // namespace

EditHistory::EditHistory(fs::path root, int limit) : root_(std::move(root)), limit_(std::max(1, limit)) {}

void EditHistory::load(std::vector<std::string>* problems) {
  const fs::path file = historyFile();
  std::ifstream in(file);
  if (!in) return;
  try {
    nlohmann::json j;
    j = io::loadJsonFile(file);  // bounded: its size, its nesting, numbers that fit
    std::vector<Edit> edits;
    for (const auto& e : j.at("edits")) {
      Edit edit{io::jsonIntValue(e.at("id"), "edits[].id", file), e.at("description").get<std::string>(), {}, true};
      for (const auto& f : e.at("files")) edit.files.push_back({f.at("path").get<std::string>(), f.at("before").get<bool>(), f.at("after").get<bool>()});
      edits.push_back(std::move(edit));
    }
    const int position = io::jsonIntValue(j.at("position"), "position", file);
    if (position < 0 || position > static_cast<int>(edits.size())) throw std::runtime_error("position out of range");
    const int nextId = j.contains("next_id") ? io::jsonIntValue(j["next_id"], "next_id", file) : 1;
    // Nothing it names is trusted: the ids become folders, the paths files that undo writes.
    checkFolder();
    if (nextId < 1 || nextId > kMaxEditId) throw Refused(file, "next_id " + std::to_string(nextId) + " is not an id from 1 to " + std::to_string(kMaxEditId));
    for (std::size_t i = 0; i < edits.size(); ++i) {
      for (std::size_t k = 0; k < i; ++k)
        if (edits[k].id == edits[i].id) throw Refused(file, "edit id " + std::to_string(edits[i].id) + " is given twice");
      checkEdit(edits[i]);
    }
    edits_ = std::move(edits);
    position_ = position;
    nextId_ = nextId;
    for (const auto& e : edits_) nextId_ = std::max(nextId_, e.id + 1);
  } catch (const Refused& e) {
    in.close();
    // A history folder outside the recording is not ours to rename things in.
    if (io::isInside(root_ / io::paths::kProcessed, folder())) setAside(file);
    refusal_ = e.detail();
    if (problems)
      problems->push_back(file.string() + ": undo history refused (" + e.detail() + "): undo and redo change no file");
  } catch (const std::exception& e) {
    in.close();
    setAside(file);
    if (problems) problems->push_back(file.string() + ": unreadable undo history (" + e.what() + "), set aside as history.json.bad");
  }
}

void EditHistory::checkFolder() const {
  // A history folder that is a link out of processed/ would have begin() write, and a dropped
  // step remove_all(), outside the recording.
  if (!io::isInside(root_ / io::paths::kProcessed, folder()))
    throw Refused(historyFile(), folder().string() + " lies outside " + (root_ / io::paths::kProcessed).string() + " (a symbolic link?)");
}

void EditHistory::checkId(int id) const {
  if (id < 1 || id > kMaxEditId)
    throw Refused(historyFile(), "edit id " + std::to_string(id) + " is not an id from 1 to " + std::to_string(kMaxEditId));
}

EditHistory::Place EditHistory::place(int id, const char* side, const fs::path& path) const {
  const fs::path file = historyFile();
  const bool annotation = isAnnotationFile(path);
  auto part = path.begin();
  if (!annotation && (path.is_absolute() || part == path.end() || *part != io::paths::kProcessed || std::next(part) == path.end()))
    throw Refused(file, "edit " + std::to_string(id) + ": '" + path.string() +
                            "' is neither a file inside processed/ nor an annotation file (the only files undo restores)");
  fs::path inProcessed;
  if (!annotation)
    for (++part; part != path.end(); ++part) inProcessed /= *part;
  try {
    Place p{annotation ? io::containedPath(root_, path, file) : io::containedPath(root_ / io::paths::kProcessed, inProcessed, file), {}};
    // Undo must not write the history's own copies (or history.json) from another step.
    if (io::isInside(folder(), p.live)) throw Refused(file, "'" + path.string() + "' is a file of the undo history itself");
    p.copy = io::containedPath(folder(), fs::path(std::to_string(id)) / side / path, file);
    return p;
  } catch (const Refused&) {
    throw;
  } catch (const io::FormatError& e) {
    throw Refused(file, "edit " + std::to_string(id) + ": " + e.detail());
  }
}

void EditHistory::checkEdit(const Edit& e) const {
  checkId(e.id);
  for (const auto& f : e.files) {
    place(e.id, "before", f.path);
    place(e.id, "after", f.path);
  }
}

void EditHistory::throwIfRefused() const {
  if (!refusal_.empty())
    throw io::FormatError(historyFile(), "the undo history was refused when the recording was opened (" + refusal_ +
                                             "); no file was changed. New edits start a new history.");
}

int EditHistory::begin(const std::string& description, const std::vector<fs::path>& files) {
  checkFolder();
  if (nextId_ >= kMaxEditId) throw io::FormatError(historyFile(), "no edit id left (" + std::to_string(kMaxEditId) + " used)");
  Edit e{nextId_, description, {}, false};
  for (const auto& f : files) e.files.push_back({f.lexically_normal(), false, false});
  checkEdit(e);  // before any copy is made: a refused step leaves nothing behind
  ++nextId_;
  try {
    capture(e, "before", &FileState::before);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(folder() / std::to_string(e.id), ec);
    throw;
  }
  pending_.push_back(e);
  return e.id;
}

void EditHistory::commit(int id, const std::vector<fs::path>& alsoChanged) {
  auto it = std::find_if(pending_.begin(), pending_.end(), [&](const Edit& e) { return e.id == id; });
  if (it == pending_.end()) return;
  Edit e = std::move(*it);
  pending_.erase(it);
  try {
    for (const auto& f : alsoChanged) {
      const auto p = f.lexically_normal();
      if (std::none_of(e.files.begin(), e.files.end(), [&](const FileState& s) { return s.path == p; })) e.files.push_back({p, false, false});
    }
    checkFolder();
    checkEdit(e);
    capture(e, "after", &FileState::after);
  } catch (...) {
    // The step cannot be kept whole: none of it is kept.
    std::error_code ec;
    fs::remove_all(folder() / std::to_string(e.id), ec);
    throw;
  }
  e.committed = true;
  // A new step drops the redo steps beyond the current position.
  for (std::size_t i = static_cast<std::size_t>(position_); i < edits_.size(); ++i) fs::remove_all(folder() / std::to_string(edits_[i].id));
  edits_.resize(static_cast<std::size_t>(position_));
  edits_.push_back(std::move(e));
  while (static_cast<int>(edits_.size()) > limit_) {
    fs::remove_all(folder() / std::to_string(edits_.front().id));
    edits_.erase(edits_.begin());
  }
  position_ = static_cast<int>(edits_.size());
  refusal_.clear();  // the refused history was set aside; this one is the user's own
  save();
}

void EditHistory::abort(int id) {
  std::erase_if(pending_, [&](const Edit& e) {
    if (e.id != id) return false;
    fs::remove_all(folder() / std::to_string(id));
    return true;
  });
}

// A refused history has no step to describe; undo() then says why.
std::string EditHistory::undoText() const {
  return position_ > 0 ? edits_[static_cast<std::size_t>(position_ - 1)].description : refusal_.empty() ? std::string() : "(refused history)";
}
std::string EditHistory::redoText() const {
  return position_ < static_cast<int>(edits_.size()) ? edits_[static_cast<std::size_t>(position_)].description
                                                      : refusal_.empty() ? std::string() : "(refused history)";
}

std::vector<fs::path> EditHistory::undo() {
  if (position_ == 0) {
    throwIfRefused();
    return {};
  }
  // The files first: if restoring throws, the history still says what the files mostly are.
  const Edit& e = edits_[static_cast<std::size_t>(position_ - 1)];
  restore(e, "before", &FileState::before);
  --position_;
  save();
  std::vector<fs::path> out;
  for (const auto& f : e.files) out.push_back(f.path);
  return out;
}

std::vector<fs::path> EditHistory::redo() {
  if (position_ == static_cast<int>(edits_.size())) {
    throwIfRefused();
    return {};
  }
  const Edit& e = edits_[static_cast<std::size_t>(position_)];
  restore(e, "after", &FileState::after);
  ++position_;
  save();
  std::vector<fs::path> out;
  for (const auto& f : e.files) out.push_back(f.path);
  return out;
}

void EditHistory::capture(Edit& e, const char* side, bool FileState::*exists) {
  for (auto& f : e.files) {
    const Place p = place(e.id, side, f.path);
    f.*exists = fs::is_regular_file(p.live);
    if (f.*exists) copyAtomic(p.live, p.copy);
  }
}

void EditHistory::restore(const Edit& e, const char* side, bool FileState::*exists) const {
  // All places first (the links may have changed since load), and every copy the step needs
  // present: a missing one would otherwise be restored as an empty file.
  checkFolder();
  std::vector<Place> places;
  for (const auto& f : e.files) {
    places.push_back(place(e.id, side, f.path));
    if (f.*exists && !fs::is_regular_file(places.back().copy))
      throw io::FormatError(places.back().copy, "the undo history's copy of " + f.path.generic_string() + " is missing; no file was changed");
  }
  for (std::size_t i = 0; i < places.size(); ++i) {
    if (e.files[i].*exists) copyAtomic(places[i].copy, places[i].live);
    else fs::remove(places[i].live);
  }
}

void EditHistory::save() const {
  nlohmann::json edits = nlohmann::json::array();
  for (const auto& e : edits_) {
    nlohmann::json files = nlohmann::json::array();
    for (const auto& f : e.files) files.push_back({{"path", f.path.generic_string()}, {"before", f.before}, {"after", f.after}});
    edits.push_back({{"id", e.id}, {"description", e.description}, {"files", files}});
  }
  fs::create_directories(folder());
  io::writeFileAtomic(folder() / "history.json", nlohmann::json{{"position", position_}, {"next_id", nextId_}, {"edits", edits}}.dump(1) + "\n");
}

}  // namespace hocap::review
