#pragma once
// The paper's measure of an annotation: the pixel distance, in every labelled RealSense image,
// between each labelled object keypoint or hand joint and the annotation's 3D point projected
// into that view. Kept per point, per frame and per image, for the table, the plots over time
// and the list of the worst images.
#include <array>
#include <map>
#include <string>
#include <vector>

#include "eval/annotation_sets.h"
#include "eval/hand_metrics.h"
#include "eval/reference_2d.h"

namespace hocap::eval {

struct ErrorStats {
  double mean = 0, std = 0, median = 0;
  std::size_t n = 0;
};
ErrorStats statsOf(const std::vector<double>& values);

struct TrackErrors {
  std::vector<double> values;                 // px, one per point
  std::vector<std::vector<double>> by_frame;  // [frame]: the values of that frame, all views
  std::size_t missing = 0;                    // labelled points the annotation has no pose for
};

struct ImageError {
  int view = 0, frame = 0;
  std::string track;  // object id, "right" or "left"
  double mean_px = 0;
};

struct Errors2D {
  // "object" (all objects), "right", "left", and each object id.
  std::map<std::string, TrackErrors> tracks;
  std::vector<ImageError> images;
  std::array<PckCounter, 2> pck;  // [side], distances normalised by the labelled hand's box
};

Errors2D measure2D(const io::Sequence& seq, const Reference2D& reference, const AnnotationSet& estimate);

}  // namespace hocap::eval
