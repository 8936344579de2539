#include "eval/hand_metrics.h"

#include <algorithm>
#include <limits>

namespace hocap::eval {

std::vector<double> normalisedJointDistances(const std::vector<std::optional<Eigen::Vector2d>>& estimate,
                                             const std::vector<std::optional<Eigen::Vector2d>>& truth) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::max()), hi = -lo;
  for (const auto& t : truth)
    if (t) {
      lo = lo.cwiseMin(*t);
      hi = hi.cwiseMax(*t);
    }
  const Eigen::Vector2d box = hi - lo;
  std::vector<double> out;
  if (!(box.x() > 1.0 && box.y() > 1.0)) return out;  // under a pixel: no scale to normalise by
  for (std::size_t j = 0; j < truth.size() && j < estimate.size(); ++j)
    if (truth[j] && estimate[j]) out.push_back((*estimate[j] - *truth[j]).cwiseQuotient(box).norm());
  return out;
}

void PckCounter::add(const std::vector<double>& distances) { distances_.insert(distances_.end(), distances.begin(), distances.end()); }

double PckCounter::pck(double threshold) const {
  if (distances_.empty()) return 0.0;
  const auto n = std::count_if(distances_.begin(), distances_.end(), [&](double d) { return d < threshold; });
  return static_cast<double>(n) / static_cast<double>(distances_.size());
}

}  // namespace hocap::eval
