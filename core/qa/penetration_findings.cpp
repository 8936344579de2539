#include "qa/penetration_findings.h"

#include <algorithm>
#include <sstream>

namespace hocap::qa {

std::vector<Finding> penetrationStretches(const std::string& track, const std::vector<std::optional<double>>& depthM, const PenetrationParams& p) {
  const int n = static_cast<int>(depthM.size());
  const auto deep = [&](int f) { return depthM[static_cast<std::size_t>(f)] && *depthM[static_cast<std::size_t>(f)] > p.min_depth_m; };
  std::vector<Finding> out;
  for (int f = 0; f < n;) {
    if (!deep(f)) {
      ++f;
      continue;
    }
    int last = f;
    for (int g = f + 1; g < n && g <= last + p.merge_gap; ++g)
      if (deep(g)) last = g;
    double worst = 0;
    for (int g = f; g <= last; ++g)
      if (depthM[static_cast<std::size_t>(g)]) worst = std::max(worst, *depthM[static_cast<std::size_t>(g)]);
    std::ostringstream d;
    d.precision(3);
    d << "hand vertices up to " << worst * 1000 << " mm inside an object";
    out.push_back({kind::kPenetration, track, "", {f, last + 1}, 12 * worst / p.min_depth_m, d.str()});
    f = last + 1;
  }
  return out;
}

}  // namespace hocap::qa
