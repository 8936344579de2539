// Reads the stages' quality.json files into tracks for the timeline. Bad content never throws:
// each malformed file or entry becomes a Problem and the rest still loads, because a review
// should not stop over one stage's stale or damaged file.
#include "review/quality_tracks.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string_view>
#include <system_error>
#include <tuple>

#include "io/format_error.h"
#include "io/yaml_fields.h"
#include "pipeline/runner.h"
#include "io/layout_paths.h"

namespace hocap::review {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Metric names that read "lower is better" win over the "higher is better" ones
// ("swapped_views" is a count of views, but of wrongly swapped ones).
constexpr std::array<std::string_view, 15> kLowerWords{"error", "rms", "reprojection", "edge", "change", "penetration",
                                                       "swap", "outlier", "fail", "residual", "dist", "drift",
                                                       "jitter", "loss", "cost"};
constexpr std::array<std::string_view, 14> kHigherWords{"iou", "coverage", "visible", "inlier", "confidence",
                                                        "presence", "fraction", "ratio", "score", "views",
                                                        "points", "joints", "pixels", "mask"};

bool contains(const std::string& text, std::string_view word) { return text.find(word) != std::string::npos; }

// Linear-interpolated quantile of sorted values.
float quantile(const std::vector<float>& sorted, float q) {
  const float pos = q * static_cast<float>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - static_cast<float>(lo)) * (sorted[hi] - sorted[lo]);
}

// Unclamped position between good (0) and bad (1): ranks frames that are both "fully bad".
std::optional<float> severity(const QualityTrack& t, int frame) {
  if (frame < 0 || frame >= static_cast<int>(t.values.size())) return std::nullopt;
  const auto& v = t.values[static_cast<std::size_t>(frame)];
  if (!v) return std::nullopt;
  const float span = t.bad - t.good;
  if (span == 0) return *v == t.good ? 0.f : 1.f;
  return std::max(0.f, (*v - t.good) / span);
}

int stageRank(const std::string& stage) {
  const auto& order = pipeline::stageOrder();
  const auto it = std::find(order.begin(), order.end(), stage);
  return static_cast<int>(it - order.begin());  // unknown stages after the known ones
}

// Objects first (by id), then the right hand, then the left (row 0 = right everywhere).
int subjectRank(const std::string& subject) {
  if (subject == "right") return 1;
  if (subject == "left") return 2;
  return 0;
}

bool trackBefore(const QualityTrack& a, const QualityTrack& b) {
  const auto ka = std::make_tuple(stageRank(a.stage), a.stage, subjectRank(a.subject), a.subject, a.metric);
  const auto kb = std::make_tuple(stageRank(b.stage), b.stage, subjectRank(b.subject), b.subject, b.metric);
  return ka < kb;
}

void addProblem(QualityTracks& q, const fs::path& file, std::string message) {
  q.problems.push_back({file.string(), std::move(message), -1});
}

// One metric's array into `track.values` (numFrames long); problems for wrong entries or length.
void readValues(const json& array, int numFrames, const fs::path& file, const std::string& where, QualityTrack& track,
                QualityTracks& out) {
  track.values.assign(static_cast<std::size_t>(numFrames), std::nullopt);
  int notNumbers = 0;
  const std::size_t n = std::min(array.size(), track.values.size());
  for (std::size_t f = 0; f < n; ++f) {
    const auto& v = array[f];
    if (v.is_null()) continue;
    if (!v.is_number()) {
      ++notNumbers;
      continue;
    }
    const auto value = static_cast<float>(v.get<double>());
    if (std::isfinite(value)) track.values[f] = value;
  }
  if (notNumbers > 0)
    addProblem(out, file, where + ": " + std::to_string(notNumbers) + " entries are neither a number nor null (read as no value)");
  if (array.size() < track.values.size())
    addProblem(out, file, where + " has " + std::to_string(array.size()) + " values for " + std::to_string(numFrames) +
                              " frames; the missing frames have no value");
  else if (array.size() > track.values.size())
    addProblem(out, file, where + " has " + std::to_string(array.size()) + " values for " + std::to_string(numFrames) +
                              " frames; the extra values are ignored");
}

// The most values any metric of `tracks` holds (its bytes bound it), at most int's range.
std::size_t longestSeries(const json& tracks) {
  std::size_t longest = 0;
  for (const auto& [subject, metrics] : tracks.items())
    if (metrics.is_object())
      for (const auto& [metric, values] : metrics.items())
        if (values.is_array()) longest = std::max(longest, values.size());
  return std::min<std::size_t>(longest, static_cast<std::size_t>(std::numeric_limits<int>::max()));
}

std::vector<fs::path> qualityFiles(const fs::path& processed, QualityTracks& out) {
  std::vector<fs::path> files;
  std::error_code ec;
  if (!fs::is_directory(processed, ec)) return files;
  fs::recursive_directory_iterator it(processed, ec), end;
  if (ec) {
    addProblem(out, processed, "cannot list the folder: " + ec.message());
    return files;
  }
  for (; it != end; it.increment(ec)) {
    if (ec) {
      addProblem(out, processed, "cannot list the folder: " + ec.message());
      break;
    }
    const fs::path& p = it->path();
    // Earlier runs' outputs kept by the runner: not the current state of the recording.
    if (it.depth() == 0 && p.filename() == "backup" && it->is_directory(ec)) {
      it.disable_recursion_pending();
      continue;
    }
    if (p.filename() == io::paths::kQualityRecord && it->is_regular_file(ec)) files.push_back(p);
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

std::optional<float> QualityTrack::badness(int frame) const {
  const auto s = severity(*this, frame);
  if (!s) return std::nullopt;
  return std::min(1.f, *s);
}

bool isHigherBetter(const std::string& metric, const std::string& unit) {
  for (const auto w : kLowerWords)
    if (contains(metric, w)) return false;
  for (const auto w : kHigherWords)
    if (contains(metric, w)) return true;
  return unit == "ratio" || unit == "count";
}

void fitBadnessAnchors(QualityTrack& track) {
  constexpr float kBadDeviations = 6;  // how many robust standard deviations from good is fully bad
  track.higherIsBetter = isHigherBetter(track.metric, track.unit);
  // Fixed scales, not a track's spread: a flag is bad at 1 however often it is set, and a
  // grade runs from 0 (as expected) to 4 (worst), e.g. object-track's start codes.
  if (track.unit == "flag" || track.unit == "grade") {
    track.higherIsBetter = false;
    track.good = 0;
    track.bad = track.unit == "flag" ? 1.f : 4.f;
    return;
  }
  std::vector<float> sorted;
  for (const auto& v : track.values)
    if (v) sorted.push_back(*v);
  if (sorted.empty()) {
    track.good = 0;
    track.bad = track.higherIsBetter ? -1.f : 1.f;
    return;
  }
  std::sort(sorted.begin(), sorted.end());
  const float median = quantile(sorted, 0.5f);
  std::vector<float> deviations;
  deviations.reserve(sorted.size());
  for (const float v : sorted) deviations.push_back(std::abs(v - median));
  std::sort(deviations.begin(), deviations.end());
  const float robustSigma = 1.4826f * quantile(deviations, 0.5f);
  const float floorSigma = track.unit == "ratio"   ? 0.01f
                           : track.unit == "count" ? std::max(0.25f, 0.02f * std::abs(median))
                                                   : std::max(1e-6f, 0.01f * std::abs(median));
  const float spread = kBadDeviations * std::max(robustSigma, floorSigma);
  track.good = median;
  track.bad = track.higherIsBetter ? median - spread : median + spread;
}

QualityTracks parseQualityJson(const std::string& text, const fs::path& file, int numFrames) {
  QualityTracks out;
  out.num_frames = std::max(0, numFrames);
  json j;
  try {
    j = io::parseJsonText(text, file);  // bounded: size, nesting, numbers
  } catch (const io::FormatError& e) {
    addProblem(out, file, e.detail() + "; its quality tracks are not shown");
    return out;
  }
  if (!j.is_object() || !j.contains("tracks") || !j["tracks"].is_object()) {
    addProblem(out, file, "no \"tracks\" object (expected {\"stage\", \"num_frames\", \"tracks\", \"units\"}); not shown");
    return out;
  }
  std::string stage;
  if (j.contains("stage") && j["stage"].is_string()) {
    stage = j["stage"].get<std::string>();
  } else {
    stage = file.parent_path().filename().string();
    addProblem(out, file, "no \"stage\" name; shown under its folder name '" + stage + "'");
  }
  if (!j.contains("num_frames") || !j["num_frames"].is_number_integer()) {
    addProblem(out, file, "no integer \"num_frames\"");
  } else {
    // As the file says (get<int>() would wrap 4294967295 to -1), and, with the recording's
    // length unknown, no longer than its longest series: each track is allocated this long.
    const auto& n = j["num_frames"];
    const long long fileFrames = n.is_number_unsigned() ? static_cast<long long>(std::min<std::uint64_t>(n.get<std::uint64_t>(), 1ull << 62))
                                                        : n.get<long long>();
    if (numFrames <= 0) {
      out.num_frames = static_cast<int>(std::clamp<long long>(fileFrames, 0, static_cast<long long>(longestSeries(j["tracks"]))));
      if (fileFrames > out.num_frames)
        addProblem(out, file, "num_frames is " + std::to_string(fileFrames) + ", more than its longest series; read as " +
                                  std::to_string(out.num_frames));
    } else if (fileFrames != numFrames) {
      addProblem(out, file, "num_frames is " + std::to_string(fileFrames) + " but the recording has " +
                                std::to_string(numFrames) + " frames (stale file?); values cut or padded to fit");
    }
  }
  std::map<std::string, std::string> units;
  if (j.contains("units")) {
    if (!j["units"].is_object()) {
      addProblem(out, file, "\"units\" is not an object; units are not shown");
    } else {
      for (const auto& [metric, unit] : j["units"].items())
        if (unit.is_string()) units[metric] = unit.get<std::string>();
    }
  }
  for (const auto& [subject, metrics] : j["tracks"].items()) {
    if (!metrics.is_object()) {
      addProblem(out, file, "track '" + subject + "' is not an object of metrics; skipped");
      continue;
    }
    for (const auto& [metric, values] : metrics.items()) {
      const std::string where = "'" + subject + "' / '" + metric + "'";
      if (!values.is_array()) {
        addProblem(out, file, where + " is not an array of per-frame values; skipped");
        continue;
      }
      QualityTrack track;
      track.stage = stage;
      track.subject = subject;
      track.metric = metric;
      if (const auto u = units.find(metric); u != units.end()) track.unit = u->second;
      readValues(values, out.num_frames, file, where, track, out);
      fitBadnessAnchors(track);
      out.tracks.push_back(std::move(track));
    }
  }
  std::stable_sort(out.tracks.begin(), out.tracks.end(), trackBefore);
  return out;
}

QualityTracks readQualityTracks(const fs::path& sequenceFolder, int numFrames) {
  QualityTracks all;
  all.num_frames = std::max(0, numFrames);
  for (const auto& file : qualityFiles(sequenceFolder / io::paths::kProcessed, all)) {
    std::error_code ec;
    if (const auto size = fs::file_size(file, ec); !ec && size > io::kMaxJsonBytes) {
      addProblem(all, file, "larger than the " + std::to_string(io::kMaxJsonBytes >> 20) + " MiB a JSON file may have; not read");
      continue;
    }
    std::ifstream in(file, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    if (!in) {
      addProblem(all, file, "cannot be read");
      continue;
    }
    auto one = parseQualityJson(text.str(), file, all.num_frames);
    if (all.num_frames == 0) all.num_frames = one.num_frames;  // unknown length: the first file's
    for (auto& t : one.tracks) all.tracks.push_back(std::move(t));
    for (auto& p : one.problems) all.problems.push_back(std::move(p));
  }
  std::stable_sort(all.tracks.begin(), all.tracks.end(), trackBefore);
  return all;
}

int nextWorstFrame(const QualityTracks& q, int from, int minGap) {
  struct Ranked {
    int frame;
    float badness;
    float severity;
  };
  std::vector<Ranked> ranking;
  for (int f = 0; f < q.num_frames; ++f) {
    std::optional<Ranked> worst;
    for (const auto& t : q.tracks) {
      const auto s = severity(t, f);
      if (!s) continue;
      if (!worst || *s > worst->severity) worst = Ranked{f, std::min(1.f, *s), *s};
    }
    if (worst) ranking.push_back(*worst);
  }
  if (ranking.empty()) return -1;
  // Worst first; among the equally (fully) bad, the further beyond the bad anchor first.
  std::stable_sort(ranking.begin(), ranking.end(), [](const Ranked& a, const Ranked& b) {
    if (a.badness != b.badness) return a.badness > b.badness;
    if (a.severity != b.severity) return a.severity > b.severity;
    return a.frame < b.frame;
  });
  if (from < 0) return ranking.front().frame;
  const auto place = std::find_if(ranking.begin(), ranking.end(), [&](const Ranked& r) { return r.frame == from; });
  const auto farFromCurrent = [&](const Ranked& r) { return std::abs(r.frame - from) > minGap; };
  // After `from`'s place, the next frame of another stretch that is bad at all; past the last
  // bad one, back to the worst.
  if (place != ranking.end()) {
    const auto next = std::find_if(place + 1, ranking.end(), [&](const Ranked& r) { return r.badness > 0 && farFromCurrent(r); });
    if (next != ranking.end()) return next->frame;
  }
  const auto wrap = std::find_if(ranking.begin(), ranking.end(), farFromCurrent);
  return wrap != ranking.end() ? wrap->frame : ranking.front().frame;
}

}  // namespace hocap::review
