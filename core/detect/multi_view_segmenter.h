#pragma once
// The built-in segmentation of all RealSense views of a recording together, frame by frame: a
// PromptSegmenter per view (a view's frames depend on each other), run in parallel, then the
// views share what they found. At a prompt's frame the clicked view's whole mask is carried
// into the other views (two carried clicks may land on one part of the object); later, a view
// that lost an object (a hand hid it for a while) takes it back from the views that still see it.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "detect/prompt_segmenter.h"

namespace hocap::detect {

class MultiViewSegmenter {
 public:
  MultiViewSegmenter(const std::vector<geometry::PinholeCamera>& cameras, int numObjects, SegmenterParams params = {},
                     std::vector<double> objectRadiiM = {});

  struct Frame {
    std::vector<cv::Mat> bgr, depth;  // per view; an empty image: the view is unreadable this frame
    // seeds[v][k]: object k's prompt points in view v (clicked there or carried), where this is
    // a prompt's frame; clicked[k]: the views object k was clicked in at this frame.
    std::vector<std::vector<std::vector<Eigen::Vector2d>>> seeds;
    std::vector<std::vector<int>> clicked;
  };
  // Segments one frame of every view, on up to `threads` threads.
  void step(const Frame& frame, int threads);

  bool segmented(int view) const { return ok_[static_cast<std::size_t>(view)] != 0; }  // this frame
  const std::string& error(int view) const { return errors_[static_cast<std::size_t>(view)]; }  // why not, if it threw
  const cv::Mat& labels(int view) const { return views_[static_cast<std::size_t>(view)].labels(); }

 private:
  void run(int view, const Frame& frame);
  void share(const Frame& frame);

  std::vector<PromptSegmenter> views_;
  std::vector<char> started_, ok_;
  std::vector<std::string> errors_;
  int K_;
};

}  // namespace hocap::detect
