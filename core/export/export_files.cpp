#include "export/export_files.h"

#include "io/atomic_write.h"
#include "io/format_error.h"
#include "io/npy.h"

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

void SharedProgress::step(const std::string& what) {
  std::lock_guard lock(mutex_);
  ++done_;
  if (progress_) progress_(done_, total_, what);
}

}  // namespace hocap::exporting
