#include "objects/registry_sql.h"

namespace hocap::objects::sql {

void fail(sqlite3* db, const std::filesystem::path& file, int rc, const std::string& doing) {
  const std::string msg = db ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  const int primary = rc & 0xff;
  if (primary == SQLITE_BUSY || primary == SQLITE_LOCKED)
    throw RegistryBusy(file, "another HO-Cap Studio is writing the object registry (" + doing +
                                 " waited for its lock and gave up); try again in a moment");
  if (primary == SQLITE_NOTADB || primary == SQLITE_CORRUPT)
    throw RegistryError(file, "not a usable object registry (" + msg + "); move it away to start a new one");
  throw RegistryError(file, doing + ": " + msg);
}

Statement::Statement(sqlite3* db, const std::filesystem::path& file, const std::string& sql) : db_(db), file_(file) {
  const int rc = sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr);
  if (rc != SQLITE_OK) fail(db_, file_, rc, "preparing '" + sql + "'");
}

Statement& Statement::bind(int i, const std::string& v) {
  check(sqlite3_bind_text(stmt_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
  return *this;
}
Statement& Statement::bind(int i, double v) {
  check(sqlite3_bind_double(stmt_, i, v));
  return *this;
}
Statement& Statement::bind(int i, std::int64_t v) {
  check(sqlite3_bind_int64(stmt_, i, v));
  return *this;
}
Statement& Statement::bindNull(int i) {
  check(sqlite3_bind_null(stmt_, i));
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  fail(db_, file_, rc, "running '" + std::string(sqlite3_sql(stmt_)) + "'");
}

std::string Statement::text(int col) const {
  const auto* p = sqlite3_column_text(stmt_, col);
  return p ? std::string(reinterpret_cast<const char*>(p)) : std::string();
}

void Statement::check(int rc) {
  if (rc != SQLITE_OK) fail(db_, file_, rc, "binding a value");
}

void exec(sqlite3* db, const std::filesystem::path& file, const std::string& sql) {
  Statement s(db, file, sql);
  while (s.step()) {
  }
}

}  // namespace hocap::objects::sql
