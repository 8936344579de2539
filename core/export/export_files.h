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

#include "concurrency/parallel_for.h"
#include "export/export_input.h"

namespace hocap::exporting {

// A byte copy; throws io::FormatError naming `from` when it cannot be read.
void copyFileAtomic(const std::filesystem::path& from, const std::filesystem::path& to);
// nlohmann prints each double in the shortest form that reads back to the same double.
void writeJsonAtomic(const std::filesystem::path& path, const nlohmann::ordered_json& json, int indent = 1);

// One warning for many files of one kind: "<n> <what> (first: <file>)"; empty for none.
std::string countedWarning(const std::vector<std::filesystem::path>& files, const std::string& what);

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

// fn(image, its camera, its result, progress) for every labelled image on `threads` threads.
// Results are kept by index, so what a format writes from them never depends on the thread
// count, and the flushes of many small files overlap.
template <typename Result, typename Fn>
std::vector<Result> forEachImage(const ExportInput& in, int threads, const ExportProgress& progress, Fn&& fn) {
  std::vector<Result> results(in.images.size());
  SharedProgress shared(progress, static_cast<int>(in.images.size()));
  concurrency::parallelFor(static_cast<int>(in.images.size()), threads, [&](std::size_t i) {
    const LabelledImage& im = in.images[i];
    fn(im, in.camera(im), results[i], shared);
  });
  return results;
}

}  // namespace hocap::exporting
