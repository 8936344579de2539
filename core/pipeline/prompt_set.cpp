#include "pipeline/prompt_set.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "io/atomic_write.h"
#include "io/format_error.h"
#include "io/safe_path.h"
#include "io/yaml_fields.h"

namespace hocap::pipeline {
namespace {

const std::vector<PromptEntry> kNoEntries;
const std::vector<FrameRange> kNoRanges;

}  // namespace

PromptSet PromptSet::read(const std::filesystem::path& file, int numFrames) {
  if (!std::filesystem::exists(file)) return {};
  const nlohmann::json j = io::loadJsonFile(file);
  return fromJson(j, file, numFrames);
}

namespace {

// A frame number of the file: an int (jsonIntValue refuses what get<int>() would wrap to a
// small or negative number), >= 0, and at most `last` when the recording's length is known.
int frameIn(const nlohmann::json& v, const std::string& where, const std::filesystem::path& file, std::optional<int> last) {
  const int f = io::jsonIntValue(v, where, file);
  if (f < 0 || (last && f > *last))
    throw io::FormatError(file, where + ": frame " + std::to_string(f) + " is outside 0.." + (last ? std::to_string(*last) : std::string()));
  return f;
}

// The last frame an entry may name and the last end a range may have (half-open), if known.
std::optional<int> lastFrame(int numFrames) { return numFrames >= 0 ? std::optional<int>(numFrames - 1) : std::nullopt; }
std::optional<int> lastEnd(int numFrames) { return numFrames >= 0 ? std::optional<int>(numFrames) : std::nullopt; }

PromptEntry readEntry(const nlohmann::json& e, const std::string& where, const std::filesystem::path& file, int numFrames) {
  if (!e.is_object()) throw io::FormatError(file, where + ": expected {\"serial\", \"frame\", \"points\"}");
  PromptEntry entry;
  entry.serial = io::jsonString(e, "serial", file);
  // A serial names the camera's image folder: one that is not a file name is no camera.
  io::requirePathComponent(entry.serial, file, where + ": the serial");
  if (e.contains("frame")) entry.frame = frameIn(e["frame"], where + ".frame", file, lastFrame(numFrames));
  const auto& points = io::jsonRequire(e, "points", file);
  if (!points.is_array()) throw io::FormatError(file, where + ".points: expected a list of [u, v, 1|0]");
  for (const auto& p : points) {
    if (!p.is_array() || p.size() < 2 || p.size() > 3 || !p[0].is_number() || !p[1].is_number() || (p.size() == 3 && !p[2].is_number_integer()))
      throw io::FormatError(file, where + ": a point is not [u, v, 1|0]");
    const double u = p[0].get<double>(), v = p[1].get<double>();
    if (!std::isfinite(u) || !std::isfinite(v)) throw io::FormatError(file, where + ": a point is not finite");
    entry.points.push_back({u, v, p.size() < 3 || p[2] == 1});
  }
  return entry;
}

}  // namespace

PromptSet PromptSet::fromJson(const nlohmann::json& j, const std::filesystem::path& file, int numFrames) {
  return io::readJsonFields(file, [&] {
    PromptSet s;
    if (!j.is_object() || !j.contains("objects") || !j["objects"].is_object())
      throw io::FormatError(file, "needs \"objects\": {\"<id>\": [...]}");
    for (const auto& [id, list] : j["objects"].items()) {
      // Object ids name folders (models/<id>/) elsewhere: one that is not a file name is no object.
      io::requirePathComponent(id, file, "objects: the object id");
      if (!list.is_array()) throw io::FormatError(file, "objects." + id + " is not a list");
      for (std::size_t i = 0; i < list.size(); ++i) {
        PromptEntry entry = readEntry(list[i], "objects." + id + "[" + std::to_string(i) + "]", file, numFrames);
        if (!entry.points.empty()) s.objects_[id].push_back(std::move(entry));
      }
    }
    if (j.contains("absent")) {
      if (!j["absent"].is_object()) throw io::FormatError(file, "absent: expected {\"<id>\": [[A, B], ...]}");
      for (const auto& [id, ranges] : j["absent"].items()) {
        io::requirePathComponent(id, file, "absent: the object id");
        if (!ranges.is_array()) throw io::FormatError(file, "absent." + id + " is not a list of [A, B]");
        for (std::size_t i = 0; i < ranges.size(); ++i) {
          const auto& r = ranges[i];
          const std::string where = "absent." + id + "[" + std::to_string(i) + "]";
          if (!r.is_array() || r.size() != 2) throw io::FormatError(file, where + ": a range is not [A, B] with 0 <= A < B");
          const int a = frameIn(r[0], where + "[0]", file, lastEnd(numFrames));
          const int b = frameIn(r[1], where + "[1]", file, lastEnd(numFrames));
          if (b <= a) throw io::FormatError(file, where + ": a range is not [A, B] with 0 <= A < B");
          s.markAbsent(id, {a, b});
        }
      }
    }
    return s;
  });
}

nlohmann::json PromptSet::toJson() const {
  nlohmann::json objects = nlohmann::json::object();
  for (const auto& [id, list] : objects_) {
    auto& out = objects[id] = nlohmann::json::array();
    for (const auto& e : list) {
      nlohmann::json points = nlohmann::json::array();
      for (const auto& p : e.points) points.push_back({p.u, p.v, p.positive ? 1 : 0});
      out.push_back({{"serial", e.serial}, {"frame", e.frame}, {"points", points}});
    }
  }
  nlohmann::json j{{"objects", objects}};
  if (!absent_.empty()) {
    auto& a = j["absent"] = nlohmann::json::object();
    for (const auto& [id, ranges] : absent_)
      for (const auto& r : ranges) a[id].push_back({r.begin, r.end});
  }
  return j;
}

void PromptSet::write(const std::filesystem::path& file) const {
  std::filesystem::create_directories(file.parent_path());
  io::writeFileAtomic(file, toJson().dump(2) + "\n");
}

const PromptEntry* PromptSet::entry(const std::string& object, const std::string& serial, int frame) const {
  for (const auto& e : entries(object))
    if (e.serial == serial && e.frame == frame) return &e;
  return nullptr;
}

PromptEntry& PromptSet::entryFor(const std::string& object, const std::string& serial, int frame) {
  auto& list = objects_[object];
  for (auto& e : list)
    if (e.serial == serial && e.frame == frame) return e;
  list.push_back({serial, frame, {}});
  return list.back();
}

const std::vector<PromptEntry>& PromptSet::entries(const std::string& object) const {
  const auto it = objects_.find(object);
  return it == objects_.end() ? kNoEntries : it->second;
}

std::vector<std::string> PromptSet::objects() const {
  std::vector<std::string> out;
  for (const auto& [id, list] : objects_)
    if (!list.empty()) out.push_back(id);
  return out;
}

void PromptSet::addPoint(const std::string& object, const std::string& serial, int frame, PromptPoint p) {
  entryFor(object, serial, frame).points.push_back(p);
}

std::optional<std::pair<std::string, int>> PromptSet::pointNear(const std::string& serial, int frame, double u, double v, double radius) const {
  std::optional<std::pair<std::string, int>> best;
  double bestD2 = radius * radius;
  for (const auto& [id, list] : objects_)
    for (const auto& e : list) {
      if (e.serial != serial || e.frame != frame) continue;
      for (std::size_t i = 0; i < e.points.size(); ++i) {
        const double d2 = (e.points[i].u - u) * (e.points[i].u - u) + (e.points[i].v - v) * (e.points[i].v - v);
        if (d2 <= bestD2) bestD2 = d2, best = std::make_pair(id, static_cast<int>(i));
      }
    }
  return best;
}

void PromptSet::movePoint(const std::string& object, const std::string& serial, int frame, int index, double u, double v) {
  auto& pts = entryFor(object, serial, frame).points;
  if (index < 0 || index >= static_cast<int>(pts.size())) return;
  pts[static_cast<std::size_t>(index)].u = u;
  pts[static_cast<std::size_t>(index)].v = v;
}

void PromptSet::removePoint(const std::string& object, const std::string& serial, int frame, int index) {
  auto& pts = entryFor(object, serial, frame).points;
  if (index >= 0 && index < static_cast<int>(pts.size())) pts.erase(pts.begin() + index);
  prune(object);
}

void PromptSet::prune(const std::string& object) {
  auto it = objects_.find(object);
  if (it == objects_.end()) return;
  std::erase_if(it->second, [](const PromptEntry& e) { return e.points.empty(); });
  if (it->second.empty()) objects_.erase(it);
}

const std::vector<FrameRange>& PromptSet::absent(const std::string& object) const {
  const auto it = absent_.find(object);
  return it == absent_.end() ? kNoRanges : it->second;
}

void PromptSet::markAbsent(const std::string& object, FrameRange range, bool remove) {
  if (range.size() == 0) return;
  auto& ranges = absent_[object];
  // Interval arithmetic, never a flag per frame: a file's range [0, 2^31) must not cost 2 GiB.
  // The ranges are sorted and disjoint; each loses its part inside `range`, and an addition
  // then puts `range` back, merged with every range it overlaps or touches.
  std::vector<FrameRange> next;
  for (const auto& r : ranges) {
    if (r.end <= range.begin || r.begin >= range.end) {
      next.push_back(r);
      continue;
    }
    if (r.begin < range.begin) next.push_back({r.begin, range.begin});
    if (r.end > range.end) next.push_back({range.end, r.end});
  }
  if (!remove) {
    FrameRange merged = range;
    std::vector<FrameRange> kept;
    for (const auto& r : next) {
      if (r.end < merged.begin || r.begin > merged.end) kept.push_back(r);
      else merged = {std::min(merged.begin, r.begin), std::max(merged.end, r.end)};
    }
    kept.push_back(merged);
    next = std::move(kept);
  }
  std::sort(next.begin(), next.end(), [](const FrameRange& a, const FrameRange& b) { return a.begin < b.begin; });
  ranges = std::move(next);
  if (ranges.empty()) absent_.erase(object);
}

bool PromptSet::isAbsent(const std::string& object, int frame) const {
  for (const auto& r : absent(object))
    if (r.contains(frame)) return true;
  return false;
}

int PromptSet::pointCount() const {
  int n = 0;
  for (const auto& [id, list] : objects_)
    for (const auto& e : list) n += static_cast<int>(e.points.size());
  return n;
}

}  // namespace hocap::pipeline
