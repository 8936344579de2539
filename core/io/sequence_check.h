#pragma once
// The strict checks behind `hocap info`: every frame file of every view, and every annotation
// file the format defines, against the shapes that meta implies.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "io/problem.h"
#include "io/sequence.h"

namespace hocap::io {

enum class CheckDepth {
  Quick,   // file presence; headers of the first and last frame of each view
  Headers, // presence and the header and end marker of every image (the default)
  Decode,  // every image decoded, every label file read in full
};

Problems checkFrames(const Sequence& seq, CheckDepth depth = CheckDepth::Headers);

struct AnnotationSurvey {
  std::map<std::string, std::vector<std::size_t>> shapes;  // path relative to the sequence -> shape
  std::map<std::string, int> labelCounts;                  // serial -> number of label files
  Problems problems;
};

// Known annotation files (root poses, processed/ stage results, ground truth), their dtypes and
// shapes checked; label files: presence per frame, and content of a sample (all with Decode).
AnnotationSurvey surveyAnnotations(const Sequence& seq, CheckDepth depth = CheckDepth::Headers);

}  // namespace hocap::io
