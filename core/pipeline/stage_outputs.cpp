#include "pipeline/stage_outputs.h"

#include <chrono>
#include <ctime>

#include "io/atomic_write.h"

namespace hocap::pipeline {
namespace {

std::string timestamp() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y%m%dT%H%M%S", &tm);
  char out[48];
  std::snprintf(out, sizeof out, "%s.%03dZ", buf, static_cast<int>(ms));
  return out;
}

}  // namespace

void StageOutputs::add(std::filesystem::path path, std::vector<std::byte> bytes) { files_.emplace_back(std::move(path), std::move(bytes)); }

void StageOutputs::add(std::filesystem::path path, const std::string& text) {
  const auto* b = reinterpret_cast<const std::byte*>(text.data());
  files_.emplace_back(std::move(path), std::vector<std::byte>(b, b + text.size()));
}

std::vector<std::filesystem::path> StageOutputs::paths() const {
  std::vector<std::filesystem::path> out;
  for (const auto& f : files_) out.push_back(f.first);
  return out;
}

std::filesystem::path StageOutputs::commit(const std::filesystem::path& processed, const std::string& stage) const {
  std::filesystem::path backup;
  for (const auto& [path, bytes] : files_) {
    if (std::filesystem::exists(path)) {
      if (backup.empty()) backup = processed / "backup" / stage / timestamp();
      // Keep the path below processed/ (or the root) so a backup can be put back as it was.
      std::error_code ec;
      auto rel = std::filesystem::relative(path, processed, ec);
      if (ec || rel.empty() || rel.native().starts_with("..")) rel = std::filesystem::relative(path, processed.parent_path(), ec);
      // Outside the sequence too (the subject's calibration/mano/): under external/ with its
      // whole path, never above the backup folder.
      if (ec || rel.empty() || rel.native().starts_with("..")) rel = std::filesystem::path("external") / std::filesystem::absolute(path).relative_path();
      const auto dst = backup / rel;
      std::filesystem::create_directories(dst.parent_path());
      std::filesystem::copy_file(path, dst, std::filesystem::copy_options::overwrite_existing);
    }
    io::writeFileAtomic(path, bytes);
  }
  return backup;
}

}  // namespace hocap::pipeline
