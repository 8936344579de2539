#include "qa/stretches.h"

#include <algorithm>
#include <cmath>

namespace hocap::qa {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

std::pair<double, double> robustSpread(const Series& values) {
  std::vector<double> v;
  for (const auto& x : values)
    if (x) v.push_back(*x);
  const double m = median(v);
  for (auto& x : v) x = std::abs(x - m);
  return {m, 1.4826 * median(v)};
}

std::vector<pipeline::FrameRange> flaggedStretches(const std::vector<bool>& flagged, int mergeGap) {
  const int n = static_cast<int>(flagged.size());
  std::vector<pipeline::FrameRange> out;
  for (int f = 0; f < n;) {
    if (!flagged[static_cast<std::size_t>(f)]) {
      ++f;
      continue;
    }
    int last = f;
    for (int g = f + 1; g < n && g <= last + mergeGap; ++g)
      if (flagged[static_cast<std::size_t>(g)]) last = g;
    out.push_back({f, last + 1});
    f = last + 1;
  }
  return out;
}

std::vector<OutlierRun> outlierRuns(const Series& values, const OutlierRule& rule, double* medianOut) {
  const auto [m, spread] = robustSpread(values);
  if (medianOut) *medianOut = m;
  const double scale = std::max(spread, rule.floor);
  std::vector<double> z(values.size(), 0.0);
  std::vector<bool> flagged(values.size(), false);
  for (std::size_t f = 0; f < values.size(); ++f) {
    if (!values[f] || scale <= 0) continue;
    z[f] = (*values[f] - m) / scale;
    flagged[f] = z[f] >= rule.min_score && *values[f] >= rule.min_value;
  }
  std::vector<OutlierRun> out;
  for (const auto& run : flaggedStretches(flagged, rule.merge_gap)) {
    double worstZ = 0;
    for (int f = run.begin; f < run.end; ++f) worstZ = std::max(worstZ, z[static_cast<std::size_t>(f)]);
    out.push_back({run, worstZ, maxOver(values, run)});
  }
  return out;
}

double maxOver(const Series& values, pipeline::FrameRange range) {
  double worst = 0;
  for (int f = std::max(0, range.begin); f < range.end && f < static_cast<int>(values.size()); ++f)
    if (values[static_cast<std::size_t>(f)]) worst = std::max(worst, *values[static_cast<std::size_t>(f)]);
  return worst;
}

}  // namespace hocap::qa
