#pragma once
// One camera feed at one frame, decoded for the camera grid: the colour image at a reduced
// size (the grid shows 9 feeds at once, so decoding at 1/2 or 1/4 is what keeps playback at
// 30 fps on 2 cores), and the layers drawn over it (labels, 2D hand joints, projected object
// meshes, depth). Layers are kept apart so toggling one re-composes without decoding again.
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "io/problem.h"
#include "review/review_data.h"

namespace hocap::review {

enum Layer : unsigned { kMasks = 1u, kKeypoints = 2u, kMeshes = 4u, kDepth = 8u };
using Layers = unsigned;

struct ViewFrame {
  int view = -1;
  int frame = -1;
  int reduce = 1;           // 1, 2, 4 or 8: the image is 1/reduce of the camera's size
  cv::Mat color;            // CV_8UC3 BGR; empty when it could not be read
  cv::Mat labels;           // CV_8UC1 seg_mask values (0 bg, 1..K objects, 5 right, 6 left); may be empty
  std::string labelSource;  // "labels" (label npz), "masks" (segmentation), or empty
  cv::Mat depth;            // CV_16UC1 mm at the reduced size (kDepth only)
  cv::Mat meshLabels;       // CV_8UC1 object index + 1 of the projected meshes (kMeshes only)
  // 2D joints per side (0 right, 1 left) in reduced-image pixels; NaN = missing; empty = no hand.
  std::array<std::vector<cv::Point2f>, 2> joints;
  std::string error;        // what is broken for this view-frame, naming the file ("" = fine)
  io::Problems problems;    // the same, each with the file's full path (for the Problems dock)
};

// `layers` chooses what is read beyond the colour image. Never throws: failures go into error.
ViewFrame readViewFrame(const ReviewData& data, int view, int frame, int reduce, Layers layers);

// The feed as shown: colour with the chosen layers drawn over it (a tint and outline per mask
// value, mesh outlines, hand skeletons, or a depth colour map instead of the colour).
cv::Mat composeViewFrame(const ViewFrame& f, Layers layers);

}  // namespace hocap::review
