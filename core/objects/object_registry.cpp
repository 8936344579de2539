#include "objects/object_registry.h"

#include <chrono>
#include <thread>

#include <sqlite3.h>

#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "io/object_list.h"
#include "io/utc_time.h"
#include "io/yaml_fields.h"
#include "objects/registry_sql.h"

namespace hocap::objects {
namespace fs = std::filesystem;

using sql::exec;
using sql::Statement;
using sql::WriteTransaction;

namespace {

constexpr const char* kColumns = "id, name, textured_mesh, cleaned_mesh, keypoints, symmetry, units_scale, created, modified";

// Milliseconds, so that an update right after an add still shows a later modified time.
std::string nowIso8601Utc() { return io::utcStamp(); }

ObjectRecord readRecord(const Statement& s, const fs::path& file) {
  ObjectRecord r;
  r.id = s.text(0);
  r.name = s.text(1);
  r.textured_mesh = s.text(2);
  r.cleaned_mesh = s.text(3);
  try {
    // Bounded like a JSON file (the registry is a file others hand around), and each vertex an
    // index: get<std::vector<int>>() would wrap 4294967295 to -1.
    const auto keypoints = io::parseJsonText(s.text(4), file);
    if (!keypoints.is_array()) throw std::invalid_argument("keypoints are not a list of vertex indices");
    for (std::size_t i = 0; i < keypoints.size(); ++i) {
      const int v = io::jsonIntValue(keypoints[i], "keypoints[" + std::to_string(i) + "]", file);
      if (v < 0) throw std::invalid_argument("keypoint vertex " + std::to_string(v) + " is negative");
      r.keypoint_vertices.push_back(v);
    }
    r.symmetry = symmetryFromJson(io::parseJsonText(s.text(5), file));
  } catch (const std::exception& e) {
    throw RegistryError(file, "object " + r.id + ": unreadable keypoints or symmetry (" + e.what() + ")");
  }
  r.units_scale = s.real(6);
  r.created = s.text(7);
  r.modified = s.text(8);
  return r;
}

void bindRecord(Statement& s, const ObjectRecord& r) {
  s.bind(1, r.id).bind(2, r.name).bind(3, r.textured_mesh.generic_string()).bind(4, r.cleaned_mesh.generic_string());
  s.bind(5, nlohmann::json(r.keypoint_vertices).dump()).bind(6, symmetryJson(r.symmetry).dump());
  s.bind(7, r.units_scale).bind(8, r.created).bind(9, r.modified);
}

void validate(const ObjectRecord& r, const fs::path& file) {
  if (r.id.empty()) throw RegistryError(file, "an object needs an id");
  if (!(r.units_scale > 0)) throw RegistryError(file, "object " + r.id + ": units scale must be positive");
}

int userVersion(sqlite3* db, const fs::path& file) {
  Statement s(db, file, "PRAGMA user_version");
  return s.step() ? s.integer(0) : 0;
}

}  // namespace

fs::path resolveMeshPath(const fs::path& mesh, const fs::path& datasetRoot) {
  if (mesh.empty() || mesh.is_absolute()) return mesh;
  return datasetRoot / mesh;
}

fs::path ObjectRegistry::defaultPath() {
  if (const char* r = std::getenv("HOCAP_REGISTRY"); r && *r) return r;
  if (const char* x = std::getenv("XDG_DATA_HOME"); x && *x) return fs::path(x) / "hocap-studio" / "objects.sqlite";
  if (const char* h = std::getenv("HOME"); h && *h) return fs::path(h) / ".local" / "share" / "hocap-studio" / "objects.sqlite";
  return fs::temp_directory_path() / "hocap-studio" / "objects.sqlite";
}

ObjectRegistry::ObjectRegistry(fs::path file, std::chrono::milliseconds busyTimeout) : file_(std::move(file)) {
  try {
    open(busyTimeout);
    migrate();
  } catch (...) {
    close();
    throw;
  }
}

ObjectRegistry::~ObjectRegistry() { close(); }

ObjectRegistry::ObjectRegistry(ObjectRegistry&& other) noexcept : file_(std::move(other.file_)), db_(other.db_) { other.db_ = nullptr; }

ObjectRegistry& ObjectRegistry::operator=(ObjectRegistry&& other) noexcept {
  if (this != &other) {
    close();
    file_ = std::move(other.file_);
    db_ = other.db_;
    other.db_ = nullptr;
  }
  return *this;
}

void ObjectRegistry::close() noexcept {
  if (db_) sqlite3_close_v2(db_);
  db_ = nullptr;
}

void ObjectRegistry::open(std::chrono::milliseconds busyTimeout) {
  std::error_code ec;
  if (file_.has_parent_path()) fs::create_directories(file_.parent_path(), ec);
  if (fs::is_directory(file_)) throw RegistryError(file_, "is a folder, not an object registry file");
  const int rc = sqlite3_open_v2(file_.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
  if (rc != SQLITE_OK) sql::fail(db_, file_, rc, "opening");
  sqlite3_extended_result_codes(db_, 1);
  sqlite3_busy_timeout(db_, static_cast<int>(busyTimeout.count()));
}

void ObjectRegistry::migrate() {
  // WAL: readers (the GUI's chooser) never wait for a writer, and a crash mid-write leaves the
  // file whole. The mode is stored in the file, so this is a no-op after the first open.
  // Switching a new file to WAL needs its lock for a moment, and SQLite answers BUSY at once
  // there rather than through the busy handler (two processes opening a new registry together):
  // tried again for as long as any other statement would wait.
  for (const auto until = std::chrono::steady_clock::now() + kDefaultBusyTimeout;;) {
    try {
      exec(db_, file_, "PRAGMA journal_mode=WAL");
      break;
    } catch (const RegistryBusy&) {
      if (std::chrono::steady_clock::now() > until) throw;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  if (const int v = userVersion(db_, file_); v == kSchemaVersion) return;
  WriteTransaction tx(db_, file_);
  // Read again under the lock: another process may have created the schema meanwhile.
  int version = userVersion(db_, file_);
  if (version > kSchemaVersion)
    throw RegistryError(file_, "written by a newer HO-Cap Studio (schema " + std::to_string(version) + ", this one knows " +
                                   std::to_string(kSchemaVersion) + ")");
  if (version == 0) {
    exec(db_, file_,
         "CREATE TABLE IF NOT EXISTS objects ("
         " id TEXT PRIMARY KEY NOT NULL, name TEXT NOT NULL,"
         " textured_mesh TEXT NOT NULL, cleaned_mesh TEXT NOT NULL,"
         " keypoints TEXT NOT NULL DEFAULT '[]', symmetry TEXT NOT NULL DEFAULT '{\"kind\":\"none\"}',"
         " units_scale REAL NOT NULL DEFAULT 1.0, created TEXT NOT NULL, modified TEXT NOT NULL)");
    // HO-Cap's meshes are in metres; their symmetries are not stated anywhere, so none.
    const std::string now = nowIso8601Utc();
    for (const auto& c : io::hocapObjectClasses()) {
      if (c.id == "RIGHT_HAND" || c.id == "LEFT_HAND") continue;
      ObjectRecord r;
      r.id = c.id;
      r.name = c.name;
      r.textured_mesh = fs::path("models") / c.id / "textured_mesh.obj";
      r.cleaned_mesh = fs::path("models") / c.id / "cleaned_mesh_10000.obj";
      r.created = r.modified = now;
      Statement one(db_, file_, std::string("INSERT OR IGNORE INTO objects (") + kColumns + ") VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9)");
      bindRecord(one, r);
      one.step();
    }
    version = 1;
  }
  if (version == 1) {
    // Validation label sets: the sampled images, and each annotator's clicks on them. A click
    // with null u, v is "not visible"; a target without a row is not labelled yet.
    exec(db_, file_,
         "CREATE TABLE IF NOT EXISTS label_sets (name TEXT PRIMARY KEY NOT NULL, seed INTEGER NOT NULL,"
         " params TEXT NOT NULL DEFAULT '{}', created TEXT NOT NULL)");
    exec(db_, file_,
         "CREATE TABLE IF NOT EXISTS label_images (set_name TEXT NOT NULL, idx INTEGER NOT NULL, sequence TEXT NOT NULL,"
         " serial TEXT NOT NULL, frame INTEGER NOT NULL, PRIMARY KEY (set_name, idx))");
    exec(db_, file_,
         "CREATE TABLE IF NOT EXISTS labels (set_name TEXT NOT NULL, idx INTEGER NOT NULL, annotator TEXT NOT NULL,"
         " target TEXT NOT NULL, u REAL, v REAL, seconds REAL NOT NULL DEFAULT 0, modified TEXT NOT NULL,"
         " PRIMARY KEY (set_name, idx, annotator, target))");
    version = 2;
  }
  // Later schema versions migrate here, one step at a time: if (version == 2) { ...; version = 3; }
  exec(db_, file_, "PRAGMA user_version = " + std::to_string(version));
  tx.commit();
}

std::vector<ObjectRecord> ObjectRegistry::all() const { return search(""); }

std::optional<ObjectRecord> ObjectRegistry::find(const std::string& id) const {
  Statement s(db_, file_, std::string("SELECT ") + kColumns + " FROM objects WHERE id = ?1");
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return readRecord(s, file_);
}

std::vector<ObjectRecord> ObjectRegistry::search(const std::string& text) const {
  // instr rather than LIKE: an id or name with '_' (all of HO-Cap's) must not act as a wildcard.
  Statement s(db_, file_,
              std::string("SELECT ") + kColumns +
                  " FROM objects WHERE ?1 = '' OR instr(lower(id), lower(?1)) > 0 OR instr(lower(name), lower(?1)) > 0"
                  " ORDER BY rowid");
  s.bind(1, text);
  std::vector<ObjectRecord> out;
  while (s.step()) out.push_back(readRecord(s, file_));
  return out;
}

int ObjectRegistry::count() const {
  Statement s(db_, file_, "SELECT count(*) FROM objects");
  return s.step() ? s.integer(0) : 0;
}

ObjectRecord ObjectRegistry::add(ObjectRecord record) {
  validate(record, file_);
  WriteTransaction tx(db_, file_);
  {
    Statement exists(db_, file_, "SELECT 1 FROM objects WHERE id = ?1");
    exists.bind(1, record.id);
    if (exists.step()) throw RegistryError(file_, "an object with id " + record.id + " is already registered");
  }
  record.created = record.modified = nowIso8601Utc();
  Statement ins(db_, file_, std::string("INSERT INTO objects (") + kColumns + ") VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9)");
  bindRecord(ins, record);
  ins.step();
  tx.commit();
  return record;
}

ObjectRecord ObjectRegistry::update(ObjectRecord record) {
  validate(record, file_);
  WriteTransaction tx(db_, file_);
  {
    Statement old(db_, file_, "SELECT created, modified FROM objects WHERE id = ?1");
    old.bind(1, record.id);
    if (!old.step()) throw RegistryError(file_, "no object with id " + record.id + " to update");
    record.created = old.text(0);
    record.modified = nowIso8601Utc();
  }
  Statement up(db_, file_,
               "UPDATE objects SET name=?2, textured_mesh=?3, cleaned_mesh=?4, keypoints=?5, symmetry=?6, units_scale=?7,"
               " created=?8, modified=?9 WHERE id=?1");
  bindRecord(up, record);
  up.step();
  tx.commit();
  return record;
}

bool ObjectRegistry::remove(const std::string& id) {
  WriteTransaction tx(db_, file_);
  Statement del(db_, file_, "DELETE FROM objects WHERE id = ?1");
  del.bind(1, id);
  del.step();
  const bool removed = sqlite3_changes(db_) > 0;
  tx.commit();
  return removed;
}

std::map<std::string, ObjectRecord> registeredRecords(const std::vector<std::string>& ids, fs::path file) {
  if (file.empty()) file = ObjectRegistry::defaultPath();
  std::map<std::string, ObjectRecord> out;
  std::error_code ec;
  if (!fs::exists(file, ec)) return out;
  // Read-only, without the schema migration an ObjectRegistry would run: a batch run or an
  // evaluation reads the user's registry, it never changes it (nor fails on a read-only one).
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(file.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  const std::unique_ptr<sqlite3, int (*)(sqlite3*)> closer(db, sqlite3_close_v2);
  if (rc != SQLITE_OK) sql::fail(db, file, rc, "opening read-only");
  sqlite3_extended_result_codes(db, 1);
  sqlite3_busy_timeout(db, static_cast<int>(ObjectRegistry::kDefaultBusyTimeout.count()));
  const int version = userVersion(db, file);
  if (version > ObjectRegistry::kSchemaVersion)
    throw RegistryError(file, "written by a newer HO-Cap Studio (schema " + std::to_string(version) + ")");
  if (version < 1) return out;  // still being created by its first writer: nothing registered yet
  for (const auto& id : ids) {
    Statement s(db, file, std::string("SELECT ") + kColumns + " FROM objects WHERE id = ?1");
    s.bind(1, id);
    if (s.step()) out[id] = readRecord(s, file);
  }
  return out;
}

std::map<std::string, Symmetry> registeredSymmetries(const std::vector<std::string>& ids, fs::path file) {
  const auto records = registeredRecords(ids, std::move(file));
  std::map<std::string, Symmetry> out;
  for (const auto& id : ids)
    if (const auto it = records.find(id); it != records.end()) out[id] = it->second.symmetry;
    else out[id] = {};
  return out;
}

}  // namespace hocap::objects
