#include "objects/object_registry.h"

#include <sqlite3.h>

#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <nlohmann/json.hpp>

#include "io/object_list.h"
#include "io/utc_time.h"

namespace hocap::objects {
namespace fs = std::filesystem;

namespace {

constexpr const char* kColumns = "id, name, textured_mesh, cleaned_mesh, keypoints, symmetry, units_scale, created, modified";

// Milliseconds, so that an update right after an add still shows a later modified time.
std::string nowIso8601Utc() { return io::utcStamp(); }

[[noreturn]] void fail(sqlite3* db, const fs::path& file, int rc, const std::string& doing) {
  const std::string msg = db ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  const int primary = rc & 0xff;
  if (primary == SQLITE_BUSY || primary == SQLITE_LOCKED)
    throw RegistryBusy(file, "another HO-Cap Studio is writing the object registry (" + doing +
                                 " waited for its lock and gave up); try again in a moment");
  if (primary == SQLITE_NOTADB || primary == SQLITE_CORRUPT)
    throw RegistryError(file, "not a usable object registry (" + msg + "); move it away to start a new one");
  throw RegistryError(file, doing + ": " + msg);
}

// One prepared statement; errors become RegistryError naming the file.
class Statement {
 public:
  Statement(sqlite3* db, const fs::path& file, const std::string& sql) : db_(db), file_(file) {
    const int rc = sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr);
    if (rc != SQLITE_OK) fail(db_, file_, rc, "preparing '" + sql + "'");
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, const std::string& v) {
    check(sqlite3_bind_text(stmt_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
    return *this;
  }
  Statement& bind(int i, double v) {
    check(sqlite3_bind_double(stmt_, i, v));
    return *this;
  }
  // True while there is a row.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    fail(db_, file_, rc, "running '" + std::string(sqlite3_sql(stmt_)) + "'");
  }
  std::string text(int col) const {
    const auto* p = sqlite3_column_text(stmt_, col);
    return p ? std::string(reinterpret_cast<const char*>(p)) : std::string();
  }
  double real(int col) const { return sqlite3_column_double(stmt_, col); }
  int integer(int col) const { return sqlite3_column_int(stmt_, col); }

 private:
  void check(int rc) {
    if (rc != SQLITE_OK) fail(db_, file_, rc, "binding a value");
  }
  sqlite3* db_;
  const fs::path& file_;
  sqlite3_stmt* stmt_ = nullptr;
};

void exec(sqlite3* db, const fs::path& file, const std::string& sql) {
  Statement s(db, file, sql);
  while (s.step()) {
  }
}

// BEGIN IMMEDIATE takes the write lock up front: a deferred transaction that reads first and
// then writes cannot wait for the lock (SQLite returns BUSY at once to avoid a deadlock).
class WriteTransaction {
 public:
  WriteTransaction(sqlite3* db, const fs::path& file) : db_(db), file_(file) { exec(db_, file_, "BEGIN IMMEDIATE"); }
  ~WriteTransaction() {
    if (!done_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  WriteTransaction(const WriteTransaction&) = delete;
  WriteTransaction& operator=(const WriteTransaction&) = delete;
  void commit() {
    exec(db_, file_, "COMMIT");
    done_ = true;
  }

 private:
  sqlite3* db_;
  const fs::path& file_;
  bool done_ = false;
};

ObjectRecord readRecord(const Statement& s, const fs::path& file) {
  ObjectRecord r;
  r.id = s.text(0);
  r.name = s.text(1);
  r.textured_mesh = s.text(2);
  r.cleaned_mesh = s.text(3);
  try {
    r.keypoint_vertices = nlohmann::json::parse(s.text(4)).get<std::vector<int>>();
    r.symmetry = symmetryFromJson(nlohmann::json::parse(s.text(5)));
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
  if (rc != SQLITE_OK) fail(db_, file_, rc, "opening");
  sqlite3_extended_result_codes(db_, 1);
  sqlite3_busy_timeout(db_, static_cast<int>(busyTimeout.count()));
}

void ObjectRegistry::migrate() {
  // WAL: readers (the GUI's chooser) never wait for a writer, and a crash mid-write leaves the
  // file whole. The mode is stored in the file, so this is a no-op after the first open.
  exec(db_, file_, "PRAGMA journal_mode=WAL");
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
  // Later schema versions migrate here, one step at a time: if (version == 1) { ...; version = 2; }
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

std::map<std::string, Symmetry> registeredSymmetries(const std::vector<std::string>& ids, fs::path file) {
  if (file.empty()) file = ObjectRegistry::defaultPath();
  std::map<std::string, Symmetry> out;
  for (const auto& id : ids) out[id] = {};
  std::error_code ec;
  if (!fs::exists(file, ec)) return out;
  const ObjectRegistry registry(file);
  for (const auto& id : ids)
    if (const auto r = registry.find(id)) out[id] = r->symmetry;
  return out;
}

}  // namespace hocap::objects
