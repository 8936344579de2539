#include "export/mask_stats.h"

#include <algorithm>

namespace hocap::exporting {

std::array<int, 4> MaskStats::box() const {
  if (empty()) return {-1, -1, -1, -1};
  return {min_x, min_y, max_x - min_x + 1, max_y - min_y + 1};
}

void MaskStats::add(int x, int y) {
  if (count++ == 0) {
    min_x = max_x = x;
    min_y = max_y = y;
    return;
  }
  min_x = std::min(min_x, x);
  max_x = std::max(max_x, x);
  min_y = std::min(min_y, y);
  max_y = std::max(max_y, y);
}

MaskStats maskStats(const cv::Mat& mask) {
  CV_Assert(mask.type() == CV_8UC1);
  MaskStats s;
  for (int y = 0; y < mask.rows; ++y) {
    const auto* row = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x)
      if (row[x]) s.add(x, y);
  }
  return s;
}

std::array<MaskStats, 256> labelStats(const cv::Mat& labels) {
  CV_Assert(labels.type() == CV_8UC1);
  std::array<MaskStats, 256> s{};
  for (int y = 0; y < labels.rows; ++y) {
    const auto* row = labels.ptr<std::uint8_t>(y);
    for (int x = 0; x < labels.cols; ++x) s[row[x]].add(x, y);
  }
  return s;
}

}  // namespace hocap::exporting
