#include "qa/finding.h"

#include <algorithm>
#include <sstream>

namespace hocap::qa {

void rank(std::vector<RecordingFindings>& recordings) {
  for (auto& r : recordings)
    std::stable_sort(r.findings.begin(), r.findings.end(), [](const Finding& a, const Finding& b) { return a.score > b.score; });
  std::sort(recordings.begin(), recordings.end(), [](const RecordingFindings& a, const RecordingFindings& b) {
    return a.score() != b.score() ? a.score() > b.score() : a.path < b.path;
  });
}

nlohmann::json toJson(const RecordingFindings& r, bool signs) {
  nlohmann::json rj{{"path", r.path.string()}, {"score", r.score()}, {"findings", nlohmann::json::array()}};
  for (const auto& f : r.findings) {
    nlohmann::json fj{{"kind", f.kind}, {"track", f.track}, {"frames", {f.frames.begin, f.frames.end}}, {"score", f.score}, {"detail", f.detail}};
    if (!f.serial.empty()) fj["serial"] = f.serial;
    rj["findings"].push_back(fj);
  }
  if (!r.notes.empty()) rj["notes"] = r.notes;
  if (signs) {
    rj["frames"] = r.frames;
    nlohmann::json sj = nlohmann::json::object();
    for (const auto& [name, series] : r.signs) {
      auto& a = sj[name] = nlohmann::json::array();
      for (const auto& v : series) a.push_back(v ? nlohmann::json(*v) : nlohmann::json(nullptr));
    }
    rj["signs"] = sj;
    rj["tracks"] = r.tracks;
  }
  return rj;
}

nlohmann::json toJson(const std::vector<RecordingFindings>& recordings) {
  nlohmann::json out{{"recordings", nlohmann::json::array()}};
  for (const auto& r : recordings) out["recordings"].push_back(toJson(r));
  return out;
}

RecordingFindings recordingFromJson(const nlohmann::json& j) {
  RecordingFindings r;
  r.path = j.at("path").get<std::string>();
  r.frames = j.value("frames", 0);
  for (const auto& fj : j.at("findings")) {
    Finding f;
    f.kind = fj.at("kind").get<std::string>();
    f.track = fj.at("track").get<std::string>();
    f.serial = fj.value("serial", "");
    f.frames = {fj.at("frames").at(0).get<int>(), fj.at("frames").at(1).get<int>()};
    f.score = fj.at("score").get<double>();
    f.detail = fj.at("detail").get<std::string>();
    r.findings.push_back(std::move(f));
  }
  if (j.contains("notes")) r.notes = j.at("notes").get<std::vector<std::string>>();
  if (j.contains("tracks")) r.tracks = j.at("tracks").get<std::vector<std::string>>();
  if (j.contains("signs"))
    for (const auto& [name, a] : j.at("signs").items()) {
      auto& series = r.signs[name];
      for (const auto& v : a) series.push_back(v.is_null() ? std::nullopt : std::optional<double>(v.get<double>()));
    }
  return r;
}

namespace {

// RFC 4180: a field with a comma, quote or line break is quoted, its quotes doubled.
std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (const char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace

std::string toCsv(const std::vector<RecordingFindings>& recordings) {
  std::ostringstream out;
  out << "recording,recording_score,kind,track,serial,begin,end,score,detail\n";
  for (const auto& r : recordings)
    for (const auto& f : r.findings)
      out << csvField(r.path.string()) << ',' << r.score() << ',' << f.kind << ',' << csvField(f.track) << ',' << csvField(f.serial) << ','
          << f.frames.begin << ',' << f.frames.end << ',' << f.score << ',' << csvField(f.detail) << '\n';
  return out.str();
}

bool hasFileFinding(const std::vector<RecordingFindings>& recordings) {
  for (const auto& r : recordings)
    for (const auto& f : r.findings)
      if (f.kind == kind::kFile) return true;
  return false;
}

}  // namespace hocap::qa
