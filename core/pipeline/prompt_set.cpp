#include "pipeline/prompt_set.h"

#include <algorithm>
#include <fstream>

#include "io/atomic_write.h"
#include "io/format_error.h"

namespace hocap::pipeline {
namespace {

const std::vector<PromptEntry> kNoEntries;
const std::vector<FrameRange> kNoRanges;

}  // namespace

PromptSet PromptSet::read(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return {};
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw io::FormatError(file, std::string("not JSON: ") + e.what());
  }
  return fromJson(j, file);
}

PromptSet PromptSet::fromJson(const nlohmann::json& j, const std::filesystem::path& file) {
  PromptSet s;
  try {
    if (!j.is_object() || !j.contains("objects") || !j["objects"].is_object())
      throw io::FormatError(file, "needs \"objects\": {\"<id>\": [...]}");
    for (const auto& [id, list] : j["objects"].items()) {
      if (!list.is_array()) throw io::FormatError(file, "objects." + id + " is not a list");
      for (const auto& e : list) {
        PromptEntry entry;
        entry.serial = e.at("serial").get<std::string>();
        entry.frame = e.value("frame", 0);
        if (entry.frame < 0) throw io::FormatError(file, "objects." + id + ": negative frame");
        for (const auto& p : e.at("points")) {
          if (!p.is_array() || p.size() < 2) throw io::FormatError(file, "objects." + id + ": a point is not [u, v, 1|0]");
          entry.points.push_back({p[0].get<double>(), p[1].get<double>(), p.size() < 3 || p[2].get<int>() == 1});
        }
        if (!entry.points.empty()) s.objects_[id].push_back(std::move(entry));
      }
    }
    if (j.contains("absent"))
      for (const auto& [id, ranges] : j["absent"].items())
        for (const auto& r : ranges) {
          if (!r.is_array() || r.size() != 2 || r[0].get<int>() < 0 || r[1].get<int>() <= r[0].get<int>())
            throw io::FormatError(file, "absent." + id + ": a range is not [A, B] with 0 <= A < B");
          s.markAbsent(id, {r[0].get<int>(), r[1].get<int>()});
        }
  } catch (const nlohmann::json::exception& e) {
    throw io::FormatError(file, std::string("malformed prompts: ") + e.what());
  }
  return s;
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
  // Per-frame flags over the span touched keep add and cut one simple piece of code.
  int lo = range.begin, hi = range.end;
  for (const auto& r : ranges) lo = std::min(lo, r.begin), hi = std::max(hi, r.end);
  std::vector<char> on(static_cast<std::size_t>(hi - lo), 0);
  for (const auto& r : ranges)
    for (int f = r.begin; f < r.end; ++f) on[static_cast<std::size_t>(f - lo)] = 1;
  for (int f = range.begin; f < range.end; ++f) on[static_cast<std::size_t>(f - lo)] = remove ? 0 : 1;
  ranges.clear();
  for (int f = lo; f < hi;) {
    if (!on[static_cast<std::size_t>(f - lo)]) {
      ++f;
      continue;
    }
    const int start = f;
    while (f < hi && on[static_cast<std::size_t>(f - lo)]) ++f;
    ranges.push_back({start, f});
  }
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
