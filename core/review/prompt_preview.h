#pragma once
// What the annotator sees at once after a click: the built-in segmenter's masks at the clicked
// frame in every RealSense view, from the prompts of that frame (clicked or carried), made by
// the same MultiViewSegmenter step the segment stage starts with, so the preview is the first
// frame the stage will write.
#include <atomic>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "io/sequence.h"
#include "pipeline/segmentation_source.h"
#include "pipeline/prompt_set.h"

namespace hocap::review {

struct PromptPreview {
  int frame = -1;
  std::vector<cv::Mat> labels;  // per RealSense view (0 background, k+1 object k); empty: none
  // seeds[view][object]: the prompt points there, clicked or carried from other views.
  std::vector<std::vector<std::vector<Eigen::Vector2d>>> seeds;
  std::vector<std::string> problems;
};

// `radii`: pipeline::objectRadii(seq), computed once by the caller (it reads every mesh).
PromptPreview previewPromptMasks(const io::Sequence& seq, const pipeline::PromptSet& prompts, int frame, const std::vector<double>& radii, int threads);

}  // namespace hocap::review
