#include "qa/hand_shape.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/layout_paths.h"
#include "qa/stretches.h"

namespace hocap::qa {

std::optional<HandShape> recordingHandShape(const io::Sequence& seq) {
  HandShape s;
  s.sides = seq.meta.mano_sides;
  s.subject = seq.meta.subject_id.empty() ? seq.folder.parent_path().filename().string() : seq.meta.subject_id;
  const auto record = seq.processedDir() / io::paths::kCalibrationRecordFolder / io::paths::kRunRecord;
  try {
    std::ifstream in(record);
    if (in) {
      const auto j = nlohmann::json::parse(in);
      const auto& b = j.at("parameters").at("betas");
      if (b.is_array() && b.size() == 10) {
        for (std::size_t i = 0; i < 10; ++i) s.betas[i] = b[i].get<double>();
        s.source = record.string();
        return s;
      }
    }
  } catch (const std::exception&) {
    // An unreadable record: the subject's file below is what the fits used then.
  }
  if (seq.betas.size() != 10) return std::nullopt;
  std::copy(seq.betas.begin(), seq.betas.end(), s.betas.begin());
  s.source = "the subject's shape file";
  return s;
}

void addHandShapeFindings(std::vector<RecordingFindings>& recordings, const std::vector<std::optional<HandShape>>& shapes, const HandShapeParams& p) {
  std::map<std::string, std::vector<std::size_t>> bySubject;
  for (std::size_t i = 0; i < shapes.size() && i < recordings.size(); ++i)
    if (shapes[i]) bySubject[shapes[i]->subject].push_back(i);
  for (const auto& [subject, members] : bySubject) {
    if (static_cast<int>(members.size()) < p.min_recordings) continue;
    std::array<double, 10> mid{};
    for (std::size_t b = 0; b < 10; ++b) {
      std::vector<double> v;
      for (auto i : members) v.push_back(shapes[i]->betas[b]);
      mid[b] = median(v);
    }
    std::vector<double> dist;
    for (auto i : members) {
      double d2 = 0;
      for (std::size_t b = 0; b < 10; ++b) d2 += (shapes[i]->betas[b] - mid[b]) * (shapes[i]->betas[b] - mid[b]);
      dist.push_back(std::sqrt(d2));
    }
    const double typical = std::max(median(dist), p.floor);
    for (std::size_t m = 0; m < members.size(); ++m) {
      if (dist[m] < p.min_distance || dist[m] < 3 * typical) continue;
      auto& r = recordings[members[m]];
      std::ostringstream d;
      d.precision(3);
      d << "hand shape (betas from " << shapes[members[m]]->source << ") " << dist[m] << " from " << subject << "'s median over "
        << members.size() << " recordings (typical " << median(dist) << ")";
      for (const auto& side : shapes[members[m]]->sides)
        r.findings.push_back({kind::kHandShape, side, "", {0, r.frames}, 12 * dist[m] / (3 * typical), d.str()});
    }
  }
}

}  // namespace hocap::qa
