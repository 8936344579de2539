#pragma once
// The hand measures of the HO-Cap benchmark: MPJPE (mean 3D joint error) and PCK, the share of
// 2D joints within a threshold of the truth, distances divided per axis by the size of the true
// hand's box (thresholds 0.05, 0.10, 0.15, 0.20).
#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

namespace hocap::eval {

inline constexpr std::array<double, 4> kPckThresholds{0.05, 0.10, 0.15, 0.20};

// Per joint: the estimate's 2D point, the truth's; joints missing on either side are skipped.
// Returns the normalised distances (one per joint both have); empty if the box is degenerate.
std::vector<double> normalisedJointDistances(const std::vector<std::optional<Eigen::Vector2d>>& estimate,
                                             const std::vector<std::optional<Eigen::Vector2d>>& truth);

// Accumulates normalised distances over images; pck() per threshold in [0, 1].
class PckCounter {
 public:
  void add(const std::vector<double>& distances);
  double pck(double threshold) const;
  std::size_t count() const { return distances_.size(); }

 private:
  std::vector<double> distances_;
};

}  // namespace hocap::eval
