#include "qa/dataset_spread.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "qa/stretches.h"

namespace hocap::qa {

namespace {

struct Sign {
  const char* prefix;
  const char* kind;
  const char* unit;
  double DatasetSpreadParams::*min_value;
  double floor;
};
constexpr Sign kSigns[] = {
    {"depth_mm", kind::kPoseVsDepth, "mm", &DatasetSpreadParams::depth_mm, 0.5},
    {"label_joints_px", kind::kLabel2d, "px", &DatasetSpreadParams::joints_px, 0.3},
};

bool isHand(const std::string& track) { return track == "right" || track == "left"; }

}  // namespace

void addDatasetSpreadFindings(std::vector<RecordingFindings>& recordings, const DatasetSpreadParams& p) {
  for (const auto& sign : kSigns) {
    // (recording, track, typical value), per object (objects differ in what the depth sees of
    // them: a thin or dark one is always further off) and for the hands together.
    std::map<std::string, std::vector<std::tuple<std::size_t, std::string, double>>> groups;
    for (std::size_t r = 0; r < recordings.size(); ++r)
      for (const auto& [name, series] : recordings[r].signs) {
        const std::string prefix = std::string(sign.prefix) + " ";
        if (!name.starts_with(prefix)) continue;
        std::vector<double> v;
        for (const auto& x : series)
          if (x) v.push_back(*x);
        if (v.empty()) continue;
        const std::string track = name.substr(prefix.size());
        groups[isHand(track) ? std::string("hands") : track].emplace_back(r, track, median(v));
      }
    for (const auto& [group, members] : groups) {
      std::vector<double> typical;
      for (const auto& m : members) typical.push_back(std::get<2>(m));
      // One per recording counts: a dataset of one long recording is not a dataset spread.
      std::vector<std::size_t> recs;
      for (const auto& m : members) recs.push_back(std::get<0>(m));
      std::sort(recs.begin(), recs.end());
      if (std::unique(recs.begin(), recs.end()) - recs.begin() < p.min_recordings) continue;
      const double mid = median(typical);
      std::vector<double> dev;
      for (const double t : typical) dev.push_back(std::abs(t - mid));
      const double scale = std::max(1.4826 * median(dev), sign.floor);
      for (const auto& [r, track, value] : members) {
        const double z = (value - mid) / scale;
        if (z < p.min_score || value < p.*sign.min_value) continue;
        auto& rec = recordings[r];
        std::ostringstream d;
        d.precision(3);
        d << "over the whole recording: this track's median " << value << " " << sign.unit << " against the dataset's " << mid << " "
          << sign.unit << " for " << (group == "hands" ? std::string("hands") : "this object") << " (" << typical.size() << " tracks)";
        rec.findings.push_back({sign.kind, track, "", {0, rec.frames}, z, d.str()});
      }
    }
  }
}

}  // namespace hocap::qa
