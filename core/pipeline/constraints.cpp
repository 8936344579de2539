#include "pipeline/constraints.h"

#include <array>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "geometry/se3.h"
#include "io/atomic_write.h"
#include "io/format_error.h"
#include "io/safe_path.h"
#include "io/yaml_fields.h"

namespace hocap::pipeline {
namespace {

using nlohmann::json;

// An integer in lo..hi; jsonIntValue first refuses what get<int>() would wrap around
// (4294967295 to -1, 2^32 + 5 to 5) past the range check.
int intOf(const std::filesystem::path& file, const json& v, const std::string& where, int lo, int hi, const std::string& expected) {
  const int x = io::jsonIntValue(v, where, file);
  if (x < lo || x > hi) throw io::FormatError(file, where + ": is " + std::to_string(x) + ", expected " + expected);
  return x;
}

int fieldOf(const std::filesystem::path& file, const json& j, const char* key, const std::string& where, int lo, int hi,
            const std::string& expected) {
  if (!j.is_object() || !j.contains(key)) throw io::FormatError(file, where + ": expected a \"" + key + "\" (" + expected + ")");
  return intOf(file, j[key], where + "." + key, lo, hi, expected);
}

// A frame of the recording: below `numFrames` when it is known (< 0: not known).
int frameOf(const std::filesystem::path& file, const json& j, const std::string& where, int numFrames) {
  return fieldOf(file, j, "frame", where, 0, numFrames >= 0 ? numFrames - 1 : std::numeric_limits<int>::max(),
                 numFrames >= 0 ? "a frame in 0.." + std::to_string(numFrames - 1) : std::string("an integer >= 0"));
}

template <std::size_t M>
std::array<double, M> numbers(const std::filesystem::path& file, const json& j, const char* key, const std::string& where) {
  std::array<double, M> out{};
  if (!j.contains(key) || !j[key].is_array() || j[key].size() != M)
    throw io::FormatError(file, where + ": expected \"" + key + "\" with " + std::to_string(M) + " numbers");
  for (std::size_t i = 0; i < M; ++i) {
    if (!j[key][i].is_number() || !std::isfinite(j[key][i].get<double>()))
      throw io::FormatError(file, where + ": \"" + key + "\" holds a value that is not a finite number");
    out[i] = j[key][i].get<double>();
  }
  return out;
}

Constraints parse(const std::filesystem::path& file, const json& doc, int numFrames) {
  if (!doc.is_object()) throw io::FormatError(file, "expected a JSON object with objects, hands and swap_hands");
  Constraints c;
  if (doc.contains("objects")) {
    if (!doc["objects"].is_object()) throw io::FormatError(file, "objects: expected {\"<object_id>\": [...]}");
    for (const auto& [id, list] : doc["objects"].items()) {
      // Object ids name folders (models/<id>/) elsewhere: one that is not a file name is no object.
      io::requirePathComponent(id, file, "objects: the object id");
      if (!list.is_array()) throw io::FormatError(file, "objects." + id + ": expected a list of held poses");
      for (std::size_t i = 0; i < list.size(); ++i) {
        const std::string where = "objects." + id + "[" + std::to_string(i) + "]";
        HeldObjectPose h;
        h.frame = frameOf(file, list[i], where, numFrames);
        const auto v = numbers<7>(file, list[i], "world_from_object", where);
        if (std::hypot(v[0], v[1], v[2]) == 0 && v[3] == 0) throw io::FormatError(file, where + ": the quaternion is zero");
        h.world_from_object = geometry::fromXyzwT(v);
        c.objects[id].push_back(h);
      }
    }
  }
  if (doc.contains("hands")) {
    if (!doc["hands"].is_object()) throw io::FormatError(file, "hands: expected {\"right|left\": [...]}");
    for (const auto& [side, list] : doc["hands"].items()) {
      if (side != "right" && side != "left") throw io::FormatError(file, "hands: '" + side + "' is neither right nor left");
      if (!list.is_array()) throw io::FormatError(file, "hands." + side + ": expected a list of held joints");
      for (std::size_t i = 0; i < list.size(); ++i) {
        const std::string where = "hands." + side + "[" + std::to_string(i) + "]";
        HeldHandJoint h;
        h.frame = frameOf(file, list[i], where, numFrames);
        h.joint = fieldOf(file, list[i], "joint", where, 0, 20, "a joint in 0..20 (MediaPipe order)");
        const auto w = numbers<3>(file, list[i], "world", where);
        h.world = Eigen::Vector3d(w[0], w[1], w[2]);
        c.hands[side].push_back(h);
      }
    }
  }
  if (doc.contains("swap_hands")) {
    if (!doc["swap_hands"].is_array()) throw io::FormatError(file, "swap_hands: expected a list of [A, B] frame ranges");
    for (std::size_t i = 0; i < doc["swap_hands"].size(); ++i) {
      const auto& r = doc["swap_hands"][i];
      const std::string where = "swap_hands[" + std::to_string(i) + "]";
      const std::string expected = "[A, B] with 0 <= A < B" + (numFrames >= 0 ? " <= " + std::to_string(numFrames) : std::string()) + " (half-open)";
      if (!r.is_array() || r.size() != 2) throw io::FormatError(file, where + ": expected " + expected);
      const int a = intOf(file, r[0], where + "[0]", 0, std::numeric_limits<int>::max(), expected);
      const int b = intOf(file, r[1], where + "[1]", 0, numFrames >= 0 ? numFrames : std::numeric_limits<int>::max(), expected);
      if (b <= a) throw io::FormatError(file, where + ": expected " + expected);
      c.swap_hands.push_back({a, b});
    }
  }
  return c;
}

}  // namespace

bool Constraints::swapped(int frame) const {
  // Two ranges over the same frame swap it twice, back: an annotator's second swap undoes the first.
  bool s = false;
  for (const auto& r : swap_hands) s ^= r.contains(frame);
  return s;
}

std::optional<Eigen::Isometry3d> Constraints::heldPose(const std::string& id, int frame) const {
  const auto it = objects.find(id);
  if (it == objects.end()) return std::nullopt;
  std::optional<Eigen::Isometry3d> pose;
  for (const auto& h : it->second)
    if (h.frame == frame) pose = h.world_from_object;
  return pose;
}

std::vector<HeldHandJoint> Constraints::heldJoints(const std::string& side, int frame) const {
  std::vector<HeldHandJoint> out;
  const auto it = hands.find(side);
  if (it == hands.end()) return out;
  for (const auto& h : it->second) {
    if (h.frame != frame) continue;
    std::erase_if(out, [&](const HeldHandJoint& o) { return o.joint == h.joint; });
    out.push_back(h);
  }
  return out;
}

Constraints readConstraints(const std::filesystem::path& file, int numFrames) {
  if (!std::filesystem::exists(file)) return {};
  const json doc = io::loadJsonFile(file);
  return io::readJsonFields(file, [&] { return parse(file, doc, numFrames); });
}

std::string constraintsJson(const Constraints& c) {
  json doc{{"objects", json::object()}, {"hands", json::object()}, {"swap_hands", json::array()}};
  for (const auto& [id, list] : c.objects)
    for (const auto& h : list) {
      std::array<double, 7> v{};
      geometry::toXyzwT(h.world_from_object, v);
      doc["objects"][id].push_back({{"frame", h.frame}, {"world_from_object", v}});
    }
  for (const auto& [side, list] : c.hands)
    for (const auto& h : list) doc["hands"][side].push_back({{"frame", h.frame}, {"joint", h.joint}, {"world", {h.world.x(), h.world.y(), h.world.z()}}});
  for (const auto& r : c.swap_hands) doc["swap_hands"].push_back({r.begin, r.end});
  return doc.dump(1) + "\n";
}

void writeConstraints(const std::filesystem::path& file, const Constraints& c) {
  if (!file.parent_path().empty()) std::filesystem::create_directories(file.parent_path());
  io::writeFileAtomic(file, constraintsJson(c));
}

}  // namespace hocap::pipeline
