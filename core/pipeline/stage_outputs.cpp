#include "pipeline/stage_outputs.h"

#include <chrono>
#include <ctime>

#include "io/atomic_write.h"
#include "io/utc_time.h"

namespace hocap::pipeline {
namespace {

std::string timestamp() { return io::utcStamp(std::chrono::system_clock::now(), io::StampStyle::Compact); }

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
