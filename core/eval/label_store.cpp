#include "eval/label_store.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <set>

#include "eval/reference_2d.h"
#include "io/format_error.h"
#include "io/yaml_fields.h"
#include "io/utc_time.h"
#include "objects/registry_sql.h"

namespace hocap::eval {
namespace fs = std::filesystem;
using objects::sql::Statement;
using objects::sql::WriteTransaction;

namespace {

// The key a recording is stored under: its absolute, normalised folder.
std::string sequenceKey(const fs::path& folder) { return fs::absolute(folder).lexically_normal().generic_string(); }

// Uniform in [0, n) by rejection, so that a seed draws the same images with any standard
// library (std::uniform_int_distribution's mapping is not specified).
std::uint64_t below(std::mt19937_64& rng, std::uint64_t n) {
  const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % n;
  std::uint64_t x = rng();
  while (x >= limit) x = rng();
  return x % n;
}

template <typename T>
void shuffle(std::vector<T>& v, std::mt19937_64& rng) {
  for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[below(rng, i)]);
}

void requireSet(sqlite3* db, const fs::path& file, const std::string& set) {
  Statement s(db, file, "SELECT 1 FROM label_sets WHERE name = ?1");
  s.bind(1, set);
  if (!s.step()) throw objects::RegistryError(file, "no label set named '" + set + "'");
}

}  // namespace

std::string objectTarget(const std::string& objectId, int keypoint) { return objectId + "/" + std::to_string(keypoint); }
std::string handTarget(int side, int joint) { return std::string(side == 0 ? "right/" : "left/") + std::to_string(joint); }

std::vector<LabelImage> sampleLabelImages(const std::vector<const io::Sequence*>& sequences, int count, std::uint64_t seed) {
  struct Cell {
    const io::Sequence* seq;
    std::string serial;
    int want = 0;
  };
  std::vector<Cell> cells;
  for (const auto* s : sequences)
    for (const auto& cam : s->realsense)
      if (s->numFrames() > 0) cells.push_back({s, cam.serial, 0});
  std::vector<LabelImage> out;
  if (cells.empty() || count <= 0) return out;
  std::mt19937_64 rng(seed);
  const int base = count / static_cast<int>(cells.size());
  for (auto& c : cells) c.want = base;
  std::vector<std::size_t> order(cells.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  shuffle(order, rng);
  for (int r = 0; r < count % static_cast<int>(cells.size()); ++r) ++cells[order[static_cast<std::size_t>(r)]].want;
  for (const auto& c : cells) {
    std::vector<int> frames(static_cast<std::size_t>(c.seq->numFrames()));
    for (std::size_t f = 0; f < frames.size(); ++f) frames[f] = static_cast<int>(f);
    shuffle(frames, rng);
    frames.resize(std::min(frames.size(), static_cast<std::size_t>(c.want)));
    std::sort(frames.begin(), frames.end());
    for (int f : frames) out.push_back({0, sequenceKey(c.seq->folder), c.serial, f});
  }
  shuffle(out, rng);
  for (std::size_t i = 0; i < out.size(); ++i) out[i].index = static_cast<int>(i);
  return out;
}

void LabelStore::createSet(const std::string& name, std::uint64_t seed, const std::vector<LabelImage>& images) {
  sqlite3* db = registry_.connection();
  const auto& file = registry_.file();
  if (name.empty()) throw objects::RegistryError(file, "a label set needs a name");
  // The labelling order is the index: 0..n-1, each once.
  for (std::size_t i = 0; i < images.size(); ++i)
    if (images[i].index != static_cast<int>(i)) throw objects::RegistryError(file, "label set '" + name + "': image " + std::to_string(i) + " has index " + std::to_string(images[i].index));
  WriteTransaction tx(db, file);
  {
    Statement exists(db, file, "SELECT 1 FROM label_sets WHERE name = ?1");
    exists.bind(1, name);
    if (exists.step()) throw objects::RegistryError(file, "a label set named '" + name + "' exists already");
  }
  Statement ins(db, file, "INSERT INTO label_sets (name, seed, created) VALUES (?1, ?2, ?3)");
  ins.bind(1, name).bind(2, static_cast<std::int64_t>(seed)).bind(3, io::utcStamp());
  ins.step();
  for (const auto& img : images) {
    Statement one(db, file, "INSERT INTO label_images (set_name, idx, sequence, serial, frame) VALUES (?1, ?2, ?3, ?4, ?5)");
    one.bind(1, name).bind(2, static_cast<std::int64_t>(img.index)).bind(3, img.sequence).bind(4, img.serial).bind(5, static_cast<std::int64_t>(img.frame));
    one.step();
  }
  tx.commit();
}

std::vector<LabelSetInfo> LabelStore::sets() const {
  sqlite3* db = registry_.connection();
  const auto& file = registry_.file();
  std::vector<LabelSetInfo> out;
  Statement s(db, file,
              "SELECT name, seed, created, (SELECT count(*) FROM label_images i WHERE i.set_name = s.name),"
              " (SELECT count(DISTINCT idx) FROM labels l WHERE l.set_name = s.name AND l.target != ?1) FROM label_sets s ORDER BY created, name");
  s.bind(1, std::string(kImageFinished));
  while (s.step()) {
    LabelSetInfo info;
    info.name = s.text(0);
    info.seed = static_cast<std::uint64_t>(s.integer64(1));
    info.created = s.text(2);
    info.images = s.integer(3);
    info.labelled_images = s.integer(4);
    Statement a(db, file, "SELECT DISTINCT annotator FROM labels WHERE set_name = ?1 AND target != ?2 ORDER BY annotator");
    a.bind(1, info.name).bind(2, std::string(kImageFinished));
    while (a.step()) info.annotators.push_back(a.text(0));
    out.push_back(std::move(info));
  }
  return out;
}

std::vector<LabelImage> LabelStore::images(const std::string& set) const {
  sqlite3* db = registry_.connection();
  requireSet(db, registry_.file(), set);
  Statement s(db, registry_.file(), "SELECT idx, sequence, serial, frame FROM label_images WHERE set_name = ?1 ORDER BY idx");
  s.bind(1, set);
  std::vector<LabelImage> out;
  while (s.step()) out.push_back({s.integer(0), s.text(1), s.text(2), s.integer(3)});
  return out;
}

void LabelStore::setLabel(const std::string& set, int image, const std::string& annotator, const Label& label) {
  setLabels(set, image, annotator, {label});
}

void LabelStore::setLabels(const std::string& set, int image, const std::string& annotator, const std::vector<Label>& labels) {
  sqlite3* db = registry_.connection();
  const auto& file = registry_.file();
  WriteTransaction tx(db, file);
  for (const auto& label : labels) {
    Statement s(db, file,
                "INSERT OR REPLACE INTO labels (set_name, idx, annotator, target, u, v, seconds, modified) VALUES (?1,?2,?3,?4,?5,?6,?7,?8)");
    s.bind(1, set).bind(2, static_cast<std::int64_t>(image)).bind(3, annotator).bind(4, label.target);
    if (label.uv) s.bind(5, label.uv->x()).bind(6, label.uv->y());
    else s.bindNull(5).bindNull(6);
    s.bind(7, label.seconds).bind(8, io::utcStamp());
    s.step();
  }
  tx.commit();
}

void LabelStore::clearLabel(const std::string& set, int image, const std::string& annotator, const std::string& target) {
  sqlite3* db = registry_.connection();
  const auto& file = registry_.file();
  WriteTransaction tx(db, file);
  Statement s(db, file, "DELETE FROM labels WHERE set_name = ?1 AND idx = ?2 AND annotator = ?3 AND target = ?4");
  s.bind(1, set).bind(2, static_cast<std::int64_t>(image)).bind(3, annotator).bind(4, target);
  s.step();
  tx.commit();
}

std::vector<Label> LabelStore::labels(const std::string& set, int image, const std::string& annotator) const {
  Statement s(registry_.connection(), registry_.file(),
              "SELECT target, u, v, seconds FROM labels WHERE set_name = ?1 AND idx = ?2 AND annotator = ?3 AND target != ?4 ORDER BY target");
  s.bind(1, set).bind(2, static_cast<std::int64_t>(image)).bind(3, annotator).bind(4, std::string(kImageFinished));
  std::vector<Label> out;
  while (s.step()) {
    Label l;
    l.target = s.text(0);
    if (!s.isNull(1) && !s.isNull(2)) l.uv = Eigen::Vector2d(s.real(1), s.real(2));
    l.seconds = s.real(3);
    out.push_back(std::move(l));
  }
  return out;
}

nlohmann::json LabelStore::exportJson(const std::string& set, const io::Sequence& seq, const std::string& annotator,
                                      const std::vector<std::vector<Eigen::Vector3d>>& objectKeypoints) const {
  const std::string key = sequenceKey(seq.folder);
  nlohmann::json out{{"label_set", set}, {"annotator", annotator}, {"object_keypoints", nlohmann::json::object()}, {"images", nlohmann::json::array()}};
  for (std::size_t k = 0; k < seq.objects.size() && k < objectKeypoints.size(); ++k) {
    auto& list = out["object_keypoints"][seq.objects[k].id] = nlohmann::json::array();
    for (const auto& p : objectKeypoints[k]) list.push_back({p.x(), p.y(), p.z()});
  }
  for (const auto& img : images(set)) {
    if (img.sequence != key) continue;
    std::map<std::string, Eigen::Vector2d> placed;
    for (const auto& l : labels(set, img.index, annotator))
      if (l.uv) placed[l.target] = *l.uv;
    const auto point = [&](const std::string& target) -> nlohmann::json {
      const auto it = placed.find(target);
      return it == placed.end() ? nlohmann::json() : nlohmann::json{it->second.x(), it->second.y()};
    };
    nlohmann::json e{{"serial", img.serial}, {"frame", img.frame}, {"objects", nlohmann::json::object()}};
    for (std::size_t k = 0; k < seq.objects.size() && k < objectKeypoints.size(); ++k) {
      auto& list = e["objects"][seq.objects[k].id] = nlohmann::json::array();
      for (std::size_t i = 0; i < objectKeypoints[k].size(); ++i) list.push_back(point(objectTarget(seq.objects[k].id, static_cast<int>(i))));
    }
    for (int s = 0; s < 2; ++s) {
      auto& list = e[s == 0 ? "right" : "left"] = nlohmann::json::array();
      for (int j = 0; j < 21; ++j) list.push_back(point(handTarget(s, j)));
    }
    out["images"].push_back(std::move(e));
  }
  return out;
}

int LabelStore::importJson(const std::string& set, const io::Sequence& seq, const std::string& annotator, const fs::path& file) {
  const nlohmann::json j = readLabelsFile(file);
  const std::string key = sequenceKey(seq.folder);
  std::map<std::pair<std::string, int>, int> indexOf;
  for (const auto& img : images(set))
    if (img.sequence == key) indexOf[{img.serial, img.frame}] = img.index;
  std::vector<std::pair<int, Label>> pending;
  std::set<int> finished;
  const auto take = [&](int index, const std::string& target, const nlohmann::json& p, const std::string& where) {
    if (p.is_null()) return;
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number()) throw io::FormatError(file, where + ": a point must be [u, v] or null");
    pending.push_back({index, {target, Eigen::Vector2d(p[0].get<double>(), p[1].get<double>()), 0}});
  };
  // Its nlohmann errors (a list where an object is expected) as FormatErrors naming the file.
  io::readJsonFields(file, [&] {
    for (std::size_t i = 0; i < j["images"].size(); ++i) {
      const auto& e = j["images"][i];
      const std::string where = "images[" + std::to_string(i) + "]";
      if (!e.is_object() || !e.value("serial", nlohmann::json()).is_string() || !e.value("frame", nlohmann::json()).is_number_integer())
        throw io::FormatError(file, where + ": needs \"serial\" (string) and \"frame\" (integer)");
      // jsonIntValue: get<int>() would wrap 2^32 + 5 to 5, an image of the set.
      const int frame = io::jsonIntValue(e["frame"], where + ".frame", file);
      const auto it = indexOf.find({e["serial"].get<std::string>(), frame});
      if (it == indexOf.end())
        throw io::FormatError(file, where + ": " + e["serial"].get<std::string>() + " frame " + std::to_string(frame) +
                                        " is not an image of label set '" + set + "' in " + seq.folder.string());
      if (e.contains("objects"))
        for (const auto& [id, pts] : e["objects"].items()) {
          // Stored as a target name: only the recording's own objects, as the export writes them.
          if (std::none_of(seq.objects.begin(), seq.objects.end(), [&](const io::SequenceObject& o) { return o.id == id; }))
            throw io::FormatError(file, where + ".objects: '" + id + "' is not an object of " + seq.folder.string());
          if (!pts.is_array()) throw io::FormatError(file, where + ".objects." + id + ": expected a list of [u, v] or null");
          for (std::size_t k = 0; k < pts.size(); ++k) take(it->second, objectTarget(id, static_cast<int>(k)), pts[k], where + ".objects." + id);
        }
      for (int s = 0; s < 2; ++s) {
        const char* side = s == 0 ? "right" : "left";
        if (!e.contains(side) || e[side].is_null()) continue;
        for (std::size_t jn = 0; jn < e[side].size() && jn < 21; ++jn) take(it->second, handTarget(s, static_cast<int>(jn)), e[side][jn], where + "." + side);
      }
    }
  });
  // An image the file gives a point on is finished; one with nothing but nulls may be one the
  // export listed unlabelled, so it stays open.
  for (const auto& [index, l] : pending) finished.insert(index);
  const int points = static_cast<int>(pending.size());
  for (int index : finished) pending.push_back({index, {kImageFinished, std::nullopt, 0}});
  // All or nothing: the file was read whole before the first label is stored.
  sqlite3* db = registry_.connection();
  WriteTransaction tx(db, registry_.file());
  for (const auto& [index, l] : pending) {
    // A finished mark already there keeps its seconds (an import over work done in the view).
    Statement s(db, registry_.file(),
                l.target == kImageFinished ? "INSERT OR IGNORE INTO labels (set_name, idx, annotator, target, u, v, seconds, modified) VALUES (?1,?2,?3,?4,?5,?6,?7,?8)" :
                "INSERT OR REPLACE INTO labels (set_name, idx, annotator, target, u, v, seconds, modified) VALUES (?1,?2,?3,?4,?5,?6,?7,?8)");
    s.bind(1, set).bind(2, static_cast<std::int64_t>(index)).bind(3, annotator).bind(4, l.target);
    if (l.uv) s.bind(5, l.uv->x()).bind(6, l.uv->y());
    else s.bindNull(5).bindNull(6);
    s.bind(7, 0.0).bind(8, io::utcStamp());
    s.step();
  }
  tx.commit();
  return points;
}

bool LabelStore::hasLabelsOf(const std::string& objectId) const {
  Statement s(registry_.connection(), registry_.file(), "SELECT 1 FROM labels WHERE substr(target, 1, ?2) = ?1 LIMIT 1");
  s.bind(1, objectId + "/").bind(2, static_cast<std::int64_t>(objectId.size() + 1));
  return s.step();
}

std::map<int, double> LabelStore::finishedImages(const std::string& set, const std::string& annotator) const {
  Statement s(registry_.connection(), registry_.file(), "SELECT idx, seconds FROM labels WHERE set_name = ?1 AND annotator = ?2 AND target = ?3");
  s.bind(1, set).bind(2, annotator).bind(3, std::string(kImageFinished));
  std::map<int, double> out;
  while (s.step()) out[s.integer(0)] = s.real(1);
  return out;
}

Agreement LabelStore::agreement(const std::string& set, const std::string& a, const std::string& b) const {
  requireSet(registry_.connection(), registry_.file(), set);
  Statement s(registry_.connection(), registry_.file(),
              "SELECT x.u, x.v, y.u, y.v FROM labels x JOIN labels y ON x.set_name = y.set_name AND x.idx = y.idx AND x.target = y.target"
              " WHERE x.set_name = ?1 AND x.annotator = ?2 AND y.annotator = ?3");
  s.bind(1, set).bind(2, a).bind(3, b);
  Agreement out;
  double sum = 0;
  while (s.step()) {
    const bool va = !s.isNull(0), vb = !s.isNull(2);
    if (va != vb) {
      ++out.visibility_disagreements;
      continue;
    }
    if (!va) continue;
    const double d = std::hypot(s.real(0) - s.real(2), s.real(1) - s.real(3));
    sum += d;
    out.max_px = std::max(out.max_px, d);
    ++out.common_targets;
  }
  if (out.common_targets) out.mean_px = sum / out.common_targets;
  return out;
}

}  // namespace hocap::eval
