#pragma once
// A label file drawn over its colour image: the one picture of "what was annotated here" that
// the video export tiles and the evaluation report uses as thumbnails, so both show the same
// thing. Masks are tinted per seg_mask value and outlined (so touching objects stay apart),
// hands get their 21 joints and 20 bones, objects their index and name.
#include <array>
#include <opencv2/core.hpp>
#include <string>

#include "io/annotation_files.h"

namespace hocap::exporting {

// The 21 hand joints in MediaPipe's order, which MANO's output is reordered into (hocap-format.md):
// wrist, then thumb, index, middle, ring, little, each mcp/pip/dip/tip (thumb: cmc/mcp/ip/tip).
inline constexpr std::array<const char*, io::kNumHandJoints> kHandJointNames = {
    "wrist",      "thumb_cmc",  "thumb_mcp",  "thumb_ip",   "thumb_tip",  "index_mcp", "index_pip",
    "index_dip",  "index_tip",  "middle_mcp", "middle_pip", "middle_dip", "middle_tip", "ring_mcp",
    "ring_pip",   "ring_dip",   "ring_tip",   "little_mcp", "little_pip", "little_dip", "little_tip"};

// The 20 bones of that order (parent, child), 0-based: each finger a chain from the wrist.
inline constexpr std::array<std::array<int, 2>, 20> kHandBones = {{{0, 1},   {1, 2},   {2, 3},   {3, 4},   {0, 5},
                                                                   {5, 6},   {6, 7},   {7, 8},   {0, 9},   {9, 10},
                                                                   {10, 11}, {11, 12}, {0, 13},  {13, 14}, {14, 15},
                                                                   {15, 16}, {0, 17},  {17, 18}, {18, 19}, {19, 20}}};

// BGR colour of a seg_mask value: 1..4 objects, 5 right hand, 6 left hand (others: a hash).
cv::Scalar labelColor(int value);

// `bgr` (CV_8UC3) with `label` drawn over it. The image may be a resized copy of the one the
// label belongs to: the mask and the joints are scaled to it. Returns a new image.
cv::Mat drawLabelOverlay(const cv::Mat& bgr, const io::LabelFrame& label);

// `overlay` cropped to what `mask` labels (non-zero), with a margin, at least a third of the
// image a side and of its aspect: hands and objects fill a small part of a rig view, and a
// thumbnail is for seeing what is off. The whole image when nothing is labelled.
cv::Mat cropAroundLabels(const cv::Mat& overlay, const cv::Mat& mask);

}  // namespace hocap::exporting
