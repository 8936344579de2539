#include "review/edit_history.h"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/atomic_write.h"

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

}  // namespace

EditHistory::EditHistory(fs::path root, int limit) : root_(std::move(root)), limit_(std::max(1, limit)) {}

void EditHistory::load(std::vector<std::string>* problems) {
  const fs::path file = folder() / "history.json";
  std::ifstream in(file);
  if (!in) return;
  try {
    nlohmann::json j;
    in >> j;
    std::vector<Edit> edits;
    for (const auto& e : j.at("edits")) {
      Edit edit{e.at("id").get<int>(), e.at("description").get<std::string>(), {}, true};
      for (const auto& f : e.at("files")) edit.files.push_back({f.at("path").get<std::string>(), f.at("before").get<bool>(), f.at("after").get<bool>()});
      edits.push_back(std::move(edit));
    }
    const int position = j.at("position").get<int>();
    if (position < 0 || position > static_cast<int>(edits.size())) throw std::runtime_error("position out of range");
    edits_ = std::move(edits);
    position_ = position;
    nextId_ = j.value("next_id", 1);
    for (const auto& e : edits_) nextId_ = std::max(nextId_, e.id + 1);
  } catch (const std::exception& e) {
    in.close();
    std::error_code ec;
    fs::rename(file, fs::path(file.string() + ".bad"), ec);
    if (problems) problems->push_back(file.string() + ": unreadable undo history (" + e.what() + "), set aside as history.json.bad");
  }
}

int EditHistory::begin(const std::string& description, const std::vector<fs::path>& files) {
  Edit e{nextId_++, description, {}, false};
  for (const auto& f : files) e.files.push_back({f.lexically_normal(), false, false});
  capture(e, "before", &FileState::before);
  pending_.push_back(e);
  return e.id;
}

void EditHistory::commit(int id, const std::vector<fs::path>& alsoChanged) {
  auto it = std::find_if(pending_.begin(), pending_.end(), [&](const Edit& e) { return e.id == id; });
  if (it == pending_.end()) return;
  Edit e = std::move(*it);
  pending_.erase(it);
  for (const auto& f : alsoChanged) {
    const auto p = f.lexically_normal();
    if (std::none_of(e.files.begin(), e.files.end(), [&](const FileState& s) { return s.path == p; })) e.files.push_back({p, false, false});
  }
  capture(e, "after", &FileState::after);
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
  save();
}

void EditHistory::abort(int id) {
  std::erase_if(pending_, [&](const Edit& e) {
    if (e.id != id) return false;
    fs::remove_all(folder() / std::to_string(id));
    return true;
  });
}

std::string EditHistory::undoText() const { return canUndo() ? edits_[static_cast<std::size_t>(position_ - 1)].description : std::string(); }
std::string EditHistory::redoText() const { return canRedo() ? edits_[static_cast<std::size_t>(position_)].description : std::string(); }

std::vector<fs::path> EditHistory::undo() {
  if (!canUndo()) return {};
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
  if (!canRedo()) return {};
  const Edit& e = edits_[static_cast<std::size_t>(position_)];
  restore(e, "after", &FileState::after);
  ++position_;
  save();
  std::vector<fs::path> out;
  for (const auto& f : e.files) out.push_back(f.path);
  return out;
}

void EditHistory::capture(Edit& e, const char* side, bool FileState::*exists) {
  const fs::path dir = folder() / std::to_string(e.id) / side;
  for (auto& f : e.files) {
    const fs::path live = root_ / f.path;
    f.*exists = fs::is_regular_file(live);
    if (f.*exists) copyAtomic(live, dir / f.path);
  }
}

void EditHistory::restore(const Edit& e, const char* side, bool FileState::*exists) const {
  const fs::path dir = folder() / std::to_string(e.id) / side;
  for (const auto& f : e.files) {
    const fs::path live = root_ / f.path;
    if (f.*exists) copyAtomic(dir / f.path, live);
    else fs::remove(live);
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
