#include "qa/finding.h"

#include <algorithm>

namespace hocap::qa {

void rank(std::vector<RecordingFindings>& recordings) {
  for (auto& r : recordings)
    std::stable_sort(r.findings.begin(), r.findings.end(), [](const Finding& a, const Finding& b) { return a.score > b.score; });
  std::sort(recordings.begin(), recordings.end(), [](const RecordingFindings& a, const RecordingFindings& b) {
    return a.score() != b.score() ? a.score() > b.score() : a.path < b.path;
  });
}

nlohmann::json toJson(const std::vector<RecordingFindings>& recordings) {
  nlohmann::json out{{"recordings", nlohmann::json::array()}};
  for (const auto& r : recordings) {
    nlohmann::json rj{{"path", r.path.string()}, {"score", r.score()}, {"findings", nlohmann::json::array()}};
    for (const auto& f : r.findings) {
      nlohmann::json fj{{"kind", f.kind}, {"track", f.track}, {"frames", {f.frames.begin, f.frames.end}}, {"score", f.score}, {"detail", f.detail}};
      if (!f.serial.empty()) fj["serial"] = f.serial;
      rj["findings"].push_back(fj);
    }
    if (!r.notes.empty()) rj["notes"] = r.notes;
    out["recordings"].push_back(rj);
  }
  return out;
}

bool hasFileFinding(const std::vector<RecordingFindings>& recordings) {
  for (const auto& r : recordings)
    for (const auto& f : r.findings)
      if (f.kind == kind::kFile) return true;
  return false;
}

}  // namespace hocap::qa
