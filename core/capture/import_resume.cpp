#include "capture/import_resume.h"

#include "io/atomic_write.h"
#include "io/layout_paths.h"

namespace hocap::capture {
namespace fs = std::filesystem;

nlohmann::json identityOf(const BagImportOptions& o, const fs::path& bag, const TopicMap& map) {
  nlohmann::json topics = nlohmann::json::array();
  for (const auto& c : map.realsense) topics.push_back({c.serial, c.color, c.depth});
  if (map.hololens) topics.push_back({map.hololens->serial, map.hololens->color, map.hololens->pose});
  std::error_code ec;
  const auto mtime = fs::last_write_time(bag, ec).time_since_epoch().count();
  return {{"bag", fs::absolute(bag).lexically_normal().string()},
          {"bag_size", fs::file_size(bag)},
          {"bag_mtime", static_cast<std::int64_t>(mtime)},
          {"tolerance_ms", o.tolerance_ms},
          {"keep_gaps", o.keep_gaps},
          {"script_encoders", o.script_encoders},
          {"master", map.master},
          {"topics", topics}};
}

void writeState(const fs::path& file, const nlohmann::json& identity, int numFrames, int checkpoint, bool finished) {
  io::writeFileAtomic(file, nlohmann::json{{"identity", identity}, {"num_frames", numFrames}, {"checkpoint", checkpoint}, {"finished", finished}}.dump(2) + "\n");
}

bool onlyImportRecords(const fs::path& seq) {
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(seq, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    const auto rel = it->path().lexically_relative(seq);
    auto part = rel.begin();
    if (part == rel.end() || *part != io::paths::kProcessed) return false;
    if (++part != rel.end() && *part != io::paths::kImportFolder) return false;
  }
  return !ec;
}

void removeStaleTemporaries(const fs::path& seq) {
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(seq, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    const auto name = it->path().filename().string();
    if (it->is_regular_file() && name.size() > 1 && name[0] == '.' && name.find(".tmp.") != std::string::npos) fs::remove(it->path(), ec);
  }
}

}  // namespace hocap::capture
