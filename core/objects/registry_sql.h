#pragma once
// The registry file's SQL plumbing, shared by the object registry and the label sets kept in
// the same file: prepared statements and write transactions whose failures become
// RegistryError / RegistryBusy naming the file. Internal to core/objects and core/eval.
#include <sqlite3.h>

#include <cstdint>
#include <filesystem>
#include <string>

#include "objects/object_registry.h"

namespace hocap::objects::sql {

[[noreturn]] void fail(sqlite3* db, const std::filesystem::path& file, int rc, const std::string& doing);

// One prepared statement; errors become RegistryError naming the file.
class Statement {
 public:
  Statement(sqlite3* db, const std::filesystem::path& file, const std::string& sql);
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, const std::string& v);
  Statement& bind(int i, double v);
  Statement& bind(int i, std::int64_t v);
  Statement& bindNull(int i);
  // True while there is a row.
  bool step();
  std::string text(int col) const;
  double real(int col) const { return sqlite3_column_double(stmt_, col); }
  int integer(int col) const { return sqlite3_column_int(stmt_, col); }
  std::int64_t integer64(int col) const { return sqlite3_column_int64(stmt_, col); }
  bool isNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }

 private:
  void check(int rc);
  sqlite3* db_;
  const std::filesystem::path& file_;
  sqlite3_stmt* stmt_ = nullptr;
};

void exec(sqlite3* db, const std::filesystem::path& file, const std::string& sql);

// BEGIN IMMEDIATE takes the write lock up front: a deferred transaction that reads first and
// then writes cannot wait for the lock (SQLite returns BUSY at once to avoid a deadlock).
class WriteTransaction {
 public:
  WriteTransaction(sqlite3* db, const std::filesystem::path& file) : db_(db), file_(file) { exec(db_, file_, "BEGIN IMMEDIATE"); }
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
  const std::filesystem::path& file_;
  bool done_ = false;
};

}  // namespace hocap::objects::sql
