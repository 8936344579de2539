#pragma once
// The built-in segmenter, for when there is no SAM2: from two clicks on an object in one view
// of the first frame, its mask in every view and every frame. The clicks are lifted to 3D with
// that view's depth and carried into the other views; in each view the object is what stands
// on the table top, continuous in depth with the clicks, and coloured like the object rather
// than like the hands; each next frame starts from the last mask moved by the optical flow.
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <opencv2/core.hpp>
#include <vector>

#include "geometry/pinhole_camera.h"

namespace hocap::detect {

struct SegmenterParams {
  double table_clearance_m = 0.004;  // points nearer the table than this are table
  double depth_step_m = 0.004;       // neighbours further apart in depth (plus 1% of depth) are not connected
  int roi_margin_px = 40;            // growth stays within the last mask's box plus this
  int seed_erosion_px = 0;           // the moved mask shrunk by this gives the seeds (depth holes already split it)
  double min_object_likelihood_ratio = 0.5;  // colour: P(object) / (P(object) + P(other)) above this is kept
};

struct Prompt {
  int object = 0;                        // index 0..K-1
  std::vector<Eigen::Vector3d> clicks;   // (u, v, 1 positive / 0 negative) in the prompted view
};

// The object prompts of one view at the first frame, carried from a clicked view: each positive
// click lifted to 3D at its depth and projected here; a point hidden here (the depth shows
// something nearer) is dropped.
std::vector<Eigen::Vector2d> carryClicks(const std::vector<Eigen::Vector2d>& clicks, const cv::Mat& clickedDepthMm,
                                         const geometry::PinholeCamera& clickedCamera, const cv::Mat& depthMm,
                                         const geometry::PinholeCamera& camera);

// Segments the objects of one view through a video, frame by frame.
class PromptSegmenter {
 public:
  PromptSegmenter(geometry::PinholeCamera camera, int numObjects, SegmenterParams params = {});

  // The first frame: `seeds[k]` are object k's (carried) positive clicks in this view; objects
  // without any are looked for again in later frames only through their seeds (none: empty).
  // Returns the label image (0 background, k+1 object k).
  cv::Mat start(const cv::Mat& bgr, const cv::Mat& depthMm, const std::vector<std::vector<Eigen::Vector2d>>& seeds);
  // The next frame, from the last masks.
  cv::Mat next(const cv::Mat& bgr, const cv::Mat& depthMm);

 private:
  struct Frame;
  Frame makeFrame(const cv::Mat& bgr, const cv::Mat& depthMm) const;
  cv::Mat segment(const Frame& frame, const std::vector<cv::Mat>& seedMasks, const std::vector<cv::Rect>& rois);
  void learnColours(const Frame& frame, const cv::Mat& labels);

  geometry::PinholeCamera camera_;
  int K_;
  SegmenterParams params_;
  std::optional<double> tableZ_;  // world z of the table top, from the first frame
  cv::Mat lastGray_, lastLabels_;
  // Colour histograms (16 bins a channel, Lab): each object's and everything else above the table.
  std::vector<std::vector<float>> objectColour_;
  std::vector<float> otherColour_;
};

}  // namespace hocap::detect
