#pragma once
// How the exporters write: every file atomically (io::writeFileAtomic), so an interrupted
// export leaves whole files only; JSON with doubles printed to round-trip exactly.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "export/export_input.h"

namespace hocap::exporting {

// A byte copy; throws io::FormatError naming `from` when it cannot be read.
void copyFileAtomic(const std::filesystem::path& from, const std::filesystem::path& to);
// nlohmann prints each double in the shortest form that reads back to the same double.
void writeJsonAtomic(const std::filesystem::path& path, const nlohmann::ordered_json& json, int indent = 1);

// One warning for many files of one kind: "<n> <what> (first: <file>)"; empty for none.
std::string countedWarning(const std::vector<std::filesystem::path>& files, const std::string& what);

// fn(i) for every i in [0, n) on `threads` threads (the caller's among them), so that the
// flushes of many small files overlap; the first exception is rethrown once all have stopped.
// Callers keep results per index, so what is written does not depend on the thread count.
void parallelFor(std::size_t n, int threads, const std::function<void(std::size_t)>& fn);

// An ExportProgress that may be called from several threads; counts the calls itself.
class SharedProgress {
 public:
  SharedProgress(const ExportProgress& progress, int total) : progress_(progress), total_(total) {}
  void step(const std::string& what);

 private:
  const ExportProgress& progress_;
  int total_;
  int done_ = 0;
  std::mutex mutex_;
};

}  // namespace hocap::exporting
