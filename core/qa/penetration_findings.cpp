#include "qa/penetration_findings.h"

#include <algorithm>
#include <sstream>

#include "qa/stretches.h"

namespace hocap::qa {

std::vector<Finding> penetrationStretches(const std::string& track, const std::vector<std::optional<double>>& depthM, const PenetrationParams& p) {
  std::vector<bool> deep(depthM.size(), false);
  for (std::size_t f = 0; f < depthM.size(); ++f) deep[f] = depthM[f] && *depthM[f] > p.min_depth_m;
  std::vector<Finding> out;
  for (const auto& run : flaggedStretches(deep, p.merge_gap)) {
    const double worst = maxOver(depthM, run);
    std::ostringstream d;
    d.precision(3);
    d << "hand vertices up to " << worst * 1000 << " mm inside an object";
    out.push_back({kind::kPenetration, track, "", run, 12 * worst / p.min_depth_m, d.str()});
  }
  return out;
}

}  // namespace hocap::qa
