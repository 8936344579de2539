#include "qa/scan_cache.h"

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "io/atomic_write.h"

namespace hocap::qa {
namespace fs = std::filesystem;

namespace {

// Bumped whenever what a scan finds changes for the same files: older caches are then stale.
constexpr int kScanVersion = 2;

void listInto(const fs::path& dir, const fs::path& skip, std::vector<std::string>& out) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  for (fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path() == skip) {
      it.disable_recursion_pending();
      continue;
    }
    if (!it->is_regular_file(ec)) continue;
    const auto size = it->file_size(ec);
    const auto time = it->last_write_time(ec).time_since_epoch().count();
    std::ostringstream line;
    line << it->path().lexically_relative(dir).generic_string() << '\t' << size << '\t' << time;
    out.push_back(line.str());
  }
}

std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (const unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return h;
}

nlohmann::json shapeJson(const std::optional<HandShape>& s) {
  if (!s) return nullptr;
  return {{"subject", s->subject}, {"betas", s->betas}, {"source", s->source}, {"sides", s->sides}};
}

}  // namespace

std::string recordingFingerprint(const fs::path& folder) {
  std::vector<std::string> lines{"qa scan " + std::to_string(kScanVersion)};
  listInto(folder, folder / kQaFolder, lines);
  const fs::path root = folder.parent_path().parent_path();
  for (const char* shared : {"calibration", "models"}) {
    lines.push_back(std::string("[") + shared + "]");
    listInto(root / shared, {}, lines);
  }
  std::sort(lines.begin() + 1, lines.end());
  std::string all;
  for (const auto& l : lines) all += l + '\n';
  std::ostringstream hex;
  hex << std::hex << fnv1a(all) << '-' << lines.size();
  return hex.str();
}

std::optional<CachedScan> readLastScan(const fs::path& folder, std::string* fingerprint) {
  std::ifstream in(folder / kQaFolder / kFindingsFile);
  if (!in) return std::nullopt;
  try {
    const auto j = nlohmann::json::parse(in);
    if (fingerprint) *fingerprint = j.at("fingerprint").get<std::string>();
    CachedScan c;
    c.recording = recordingFromJson(j.at("recording"));
    c.recording.path = folder;
    if (const auto& s = j.at("hand_shape"); !s.is_null()) {
      HandShape h;
      h.subject = s.at("subject").get<std::string>();
      h.betas = s.at("betas").get<std::array<double, 10>>();
      h.source = s.at("source").get<std::string>();
      h.sides = s.at("sides").get<std::vector<std::string>>();
      c.shape = h;
    }
    return c;
  } catch (const std::exception&) {
    return std::nullopt;  // unreadable or of another version: scanned again
  }
}

std::optional<CachedScan> readCachedScan(const fs::path& folder, const std::string& fingerprint) {
  std::string made;
  auto c = readLastScan(folder, &made);
  if (!c || made != fingerprint) return std::nullopt;
  return c;
}

void writeCachedScan(const fs::path& folder, const std::string& fingerprint, const CachedScan& scan) {
  const nlohmann::json j{{"fingerprint", fingerprint}, {"recording", toJson(scan.recording, true)}, {"hand_shape", shapeJson(scan.shape)}};
  const fs::path file = folder / kQaFolder / kFindingsFile;
  try {
    fs::create_directories(file.parent_path());
    io::writeFileAtomic(file, j.dump() + "\n");
  } catch (const std::exception& e) {
    throw std::runtime_error(file.string() + ": cannot be written (" + e.what() + ")");
  }
}

}  // namespace hocap::qa
