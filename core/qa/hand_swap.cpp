#include "qa/hand_swap.h"

#include <algorithm>
#include <sstream>

#include "qa/stretches.h"

namespace hocap::qa {

std::vector<Finding> handSwaps(const std::array<std::vector<std::optional<Eigen::Vector3d>>, 2>& wrist, const HandSwapParams& p) {
  const int n = static_cast<int>(std::min(wrist[0].size(), wrist[1].size()));
  const auto at = [&](int side, int f) -> const std::optional<Eigen::Vector3d>& { return wrist[static_cast<std::size_t>(side)][static_cast<std::size_t>(f)]; };
  // The labelling each frame is in (0 as at the start), and how clearly each change was seen.
  std::vector<int> state(static_cast<std::size_t>(n), 0);
  std::vector<double> strength(static_cast<std::size_t>(n), 0);  // keep / swap at a boundary
  std::vector<double> jumpMm(static_cast<std::size_t>(n), 0);
  int s = 0;
  for (int f = 0; f < n; ++f) {
    if (f > 0 && at(0, f) && at(1, f) && at(0, f - 1) && at(1, f - 1)) {
      const double keep = (*at(0, f) - *at(0, f - 1)).norm() + (*at(1, f) - *at(1, f - 1)).norm();
      const double swap = (*at(0, f) - *at(1, f - 1)).norm() + (*at(1, f) - *at(0, f - 1)).norm();
      if (keep > p.min_jump_m && swap < p.max_ratio * keep) {
        s = 1 - s;
        strength[static_cast<std::size_t>(f)] = keep / std::max(swap, 1e-3);
        jumpMm[static_cast<std::size_t>(f)] = keep * 500;  // per hand
      }
    }
    state[static_cast<std::size_t>(f)] = s;
  }
  const auto swappedState = std::count(state.begin(), state.end(), 1) * 2 > n ? 0 : 1;
  std::vector<bool> swapped(state.size());
  for (std::size_t f = 0; f < state.size(); ++f) swapped[f] = state[f] == swappedState;
  std::vector<Finding> out;
  for (const auto& run : flaggedStretches(swapped, 1)) {
    // Scored by the clearer of the stretch's two ends: 12 where trading places just passes
    // the ratio, capped below a file finding's 100.
    double clear = strength[static_cast<std::size_t>(run.begin)], jump = jumpMm[static_cast<std::size_t>(run.begin)];
    if (run.end < n) clear = std::max(clear, strength[static_cast<std::size_t>(run.end)]), jump = std::max(jump, jumpMm[static_cast<std::size_t>(run.end)]);
    const double score = std::min(90.0, 12 * clear * p.max_ratio);
    std::ostringstream d;
    d.precision(3);
    d << "left and right exchanged: both hands jump " << jump << " mm, each onto where the other was";
    for (const char* side : {"right", "left"}) out.push_back({kind::kHandSwap, side, "", run, score, d.str()});
  }
  return out;
}

}  // namespace hocap::qa
