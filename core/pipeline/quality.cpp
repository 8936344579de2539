#include "pipeline/quality.h"

#include <algorithm>
#include <cmath>

#include "io/format_error.h"
#include "io/yaml_fields.h"

namespace hocap::pipeline {

void QualityTable::set(const std::string& track, const std::string& metric, int frame, double value) {
  auto& series = tracks_[track][metric];
  if (series.size() != static_cast<std::size_t>(numFrames_)) series.resize(static_cast<std::size_t>(numFrames_));
  if (frame < 0 || frame >= numFrames_) return;
  // NaN has no place in JSON: an undefined value is a null, like a frame not computed.
  series[static_cast<std::size_t>(frame)] = std::isfinite(value) ? std::optional<double>(value) : std::nullopt;
}

std::optional<double> QualityTable::get(const std::string& track, const std::string& metric, int frame) const {
  const auto t = tracks_.find(track);
  if (t == tracks_.end()) return std::nullopt;
  const auto m = t->second.find(metric);
  if (m == t->second.end() || frame < 0 || frame >= static_cast<int>(m->second.size())) return std::nullopt;
  return m->second[static_cast<std::size_t>(frame)];
}

nlohmann::json QualityTable::toJson() const {
  nlohmann::json j{{"stage", stage_}, {"num_frames", numFrames_}, {"tracks", nlohmann::json::object()}, {"units", units_}};
  for (const auto& [track, metrics] : tracks_)
    for (const auto& [metric, series] : metrics) {
      nlohmann::json values = nlohmann::json::array();
      for (const auto& v : series) values.push_back(v ? nlohmann::json(*v) : nlohmann::json(nullptr));
      j["tracks"][track][metric] = values;
    }
  return j;
}

QualityTable QualityTable::fromJson(const nlohmann::json& j, const std::filesystem::path& file, int numFrames) {
  return io::readJsonFields(file, [&] {
    if (!j.is_object()) throw io::FormatError(file, "expected {\"stage\", \"num_frames\", \"tracks\", \"units\"}");
    const auto& tracks = io::jsonRequire(j, "tracks", file);
    if (!tracks.is_object()) throw io::FormatError(file, "tracks: expected {\"<track>\": {\"<metric>\": [...]}}");
    std::size_t longest = 0;
    for (const auto& [track, metrics] : tracks.items()) {
      if (!metrics.is_object()) throw io::FormatError(file, "tracks." + track + ": expected {\"<metric>\": [...]}");
      for (const auto& [metric, values] : metrics.items()) {
        if (!values.is_array()) throw io::FormatError(file, "tracks." + track + "." + metric + ": expected a list of numbers or null");
        longest = std::max(longest, values.size());
      }
    }
    const int n = io::jsonInt(j, "num_frames", file);
    if (n < 0 || (numFrames >= 0 && n != numFrames) || (numFrames < 0 && static_cast<std::size_t>(n) > longest))
      throw io::FormatError(file, "num_frames is " + std::to_string(n) + (numFrames >= 0 ? ", the recording has " + std::to_string(numFrames)
                                                                                          : ", its longest series " + std::to_string(longest)));
    QualityTable q(io::jsonString(j, "stage", file), n);
    if (j.contains("units"))
      for (const auto& [k, v] : j["units"].items()) q.units_[k] = v.get<std::string>();
    for (const auto& [track, metrics] : tracks.items())
      for (const auto& [metric, values] : metrics.items()) {
        auto& series = q.tracks_[track][metric];
        series.resize(static_cast<std::size_t>(q.numFrames_));
        for (std::size_t f = 0; f < values.size() && f < series.size(); ++f)
          if (!values[f].is_null()) series[f] = values[f].get<double>();
      }
    return q;
  });
}

QualityTable QualityTable::mergedOver(const QualityTable& previous, const FrameRange& range) const {
  QualityTable out = previous.numFrames_ == numFrames_ ? previous : QualityTable(stage_, numFrames_);
  out.stage_ = stage_;
  for (const auto& [k, v] : units_) out.units_[k] = v;
  for (const auto& [track, metrics] : tracks_)
    for (const auto& [metric, series] : metrics) {
      auto& dst = out.tracks_[track][metric];
      dst.resize(static_cast<std::size_t>(numFrames_));
      for (int f = range.begin; f < range.end; ++f) dst[static_cast<std::size_t>(f)] = series[static_cast<std::size_t>(f)];
    }
  return out;
}

}  // namespace hocap::pipeline
