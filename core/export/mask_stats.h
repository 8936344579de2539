#pragma once
// Pixel count and tight box of a mask, the way BOP (calc_2d_bbox) and COCO define boxes:
// [x, y, w, h] in pixels with w = max_x - min_x + 1, so a box never leaves the image it was
// measured in. One pass over a seg_mask gives the figures of every label value.
#include <array>
#include <opencv2/core.hpp>

namespace hocap::exporting {

struct MaskStats {
  long count = 0;
  int min_x = 0, min_y = 0, max_x = -1, max_y = -1;  // inclusive; max < min when empty

  bool empty() const { return count == 0; }
  std::array<int, 4> box() const;  // [x, y, w, h]; [-1, -1, -1, -1] when empty (as BOP writes it)
  void add(int x, int y);
};

// Of the non-zero pixels of a CV_8UC1 mask.
MaskStats maskStats(const cv::Mat& mask);
// Of each value 0..255 of a CV_8UC1 label image.
std::array<MaskStats, 256> labelStats(const cv::Mat& labels);

}  // namespace hocap::exporting
