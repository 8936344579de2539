#include "review/qa_marks.h"

#include <algorithm>
#include <map>
#include <numeric>

namespace hocap::review {

std::vector<QualityTrack> findingTracks(const qa::RecordingFindings& r) {
  std::map<std::tuple<std::string, std::string, std::string>, QualityTrack> byKey;
  for (const auto& f : r.findings) {
    auto& t = byKey[{f.kind, f.track, f.serial}];
    if (t.values.empty()) {
      t.stage = "qa";
      t.subject = f.serial.empty() || f.serial == f.track ? f.track : f.track + "@" + f.serial;
      t.metric = f.kind;
      t.unit = "score";
      t.values.assign(static_cast<std::size_t>(std::max(0, r.frames)), 0.0f);
      t.good = 0;
      t.bad = 12;
    }
    for (int g = std::max(0, f.frames.begin); g < std::min(r.frames, f.frames.end); ++g)
      t.values[static_cast<std::size_t>(g)] = std::max(*t.values[static_cast<std::size_t>(g)], static_cast<float>(f.score));
  }
  std::vector<QualityTrack> out;
  for (auto& [key, t] : byKey) out.push_back(std::move(t));
  return out;
}

int nextFinding(const std::vector<qa::Finding>& findings, int frame, int current) {
  if (findings.empty()) return -1;
  std::vector<int> order(findings.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    const auto &fa = findings[static_cast<std::size_t>(a)], &fb = findings[static_cast<std::size_t>(b)];
    return fa.frames.begin != fb.frames.begin ? fa.frames.begin < fb.frames.begin : fa.score > fb.score;
  });
  if (current >= 0 && current < static_cast<int>(findings.size()) && findings[static_cast<std::size_t>(current)].frames.begin == frame) {
    const auto at = std::find(order.begin(), order.end(), current);
    return at + 1 == order.end() ? order.front() : *(at + 1);
  }
  for (int i : order)
    if (findings[static_cast<std::size_t>(i)].frames.begin > frame) return i;
  return order.front();
}

}  // namespace hocap::review
