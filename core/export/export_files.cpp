#include "export/export_files.h"

#include "io/atomic_write.h"
#include "io/format_error.h"
#include "io/npy.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <thread>
#include <vector>

namespace hocap::exporting {

void copyFileAtomic(const std::filesystem::path& from, const std::filesystem::path& to) {
  if (!std::filesystem::is_regular_file(from)) throw io::FormatError(from, "file is missing");
  io::writeFileAtomic(to, io::readFileBytes(from));
}

void writeJsonAtomic(const std::filesystem::path& path, const nlohmann::ordered_json& json, int indent) {
  io::writeFileAtomic(path, json.dump(indent) + "\n");
}

std::string countedWarning(const std::vector<std::filesystem::path>& files, const std::string& what) {
  if (files.empty()) return {};
  return std::to_string(files.size()) + " " + what + " (first: " + files.front().string() + ")";
}

void parallelFor(std::size_t n, int threads, const std::function<void(std::size_t)>& fn) {
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex errorMutex;
  const auto worker = [&] {
    for (std::size_t i; (i = next++) < n;) {
      try {
        fn(i);
      } catch (...) {
        std::lock_guard lock(errorMutex);
        if (!error) error = std::current_exception();
        next = n;
      }
    }
  };
  const int t = std::clamp(threads, 1, static_cast<int>(std::max<std::size_t>(1, n)));
  std::vector<std::thread> pool;
  for (int k = 1; k < t; ++k) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

void SharedProgress::step(const std::string& what) {
  std::lock_guard lock(mutex_);
  ++done_;
  if (progress_) progress_(done_, total_, what);
}

}  // namespace hocap::exporting
