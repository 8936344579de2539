#pragma once
// The built-in segmenter, for when there is no SAM2: from two clicks on an object in one view
// of the first frame, its mask in every view and every frame. The clicks are lifted to 3D with
// that view's depth and carried into the other views; in each view the object is what stands
// on the table top, continuous in depth with the clicks, and coloured like the object rather
// than like the hands; each next frame starts from the last mask moved by the optical flow.
#include <Eigen/Geometry>
#include <array>
#include <memory>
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
  double confident_likelihood_ratio = 0.8;   // only pixels this sure of their object teach it colours
  double confident_step_factor = 3.0;        // and may bridge this many depth steps
  double radius_slack = 1.2;                 // times the object's radius ...
  double motion_per_frame_m = 0.02;          // ... plus how far it may move in a frame beyond its last motion
  double max_motion_per_frame_m = 0.1;       // a faster last motion is taken as a bad mask, not a throw
  int lost_below_px = 20;                    // a mask smaller than this has lost its object
  int reacquire_min_seeds = 8;               // fewer agreeing points from other views are not trusted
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
  // `objectRadiiM[k]`: the largest distance of object k's surface from its centre (from its
  // mesh); a mask never reaches further than that (plus the motion of a frame) from the
  // object's last centre, so it cannot creep up an arm or jump to the other hand. Empty: no bound.
  PromptSegmenter(geometry::PinholeCamera camera, int numObjects, SegmenterParams params = {},
                  std::vector<double> objectRadiiM = {});

  // The first frame: `seeds[k]` are object k's (carried) positive clicks in this view; objects
  // without any are looked for again in later frames only through their seeds (none: empty).
  // Returns the label image (0 background, k+1 object k).
  cv::Mat start(const cv::Mat& bgr, const cv::Mat& depthMm, const std::vector<std::vector<Eigen::Vector2d>>& seeds);
  // The next frame, from the last masks.
  cv::Mat next(const cv::Mat& bgr, const cv::Mat& depthMm);

  // Object k's last mask lifted to world points (every `step`-th pixel each way).
  std::vector<Eigen::Vector3f> objectPoints(int k, int step = 3) const;
  // Object k lost here (hidden for a while, or never seen), or only partly found from carried
  // clicks, but seen by other views: their points that this view sees too (its depth agrees)
  // seed it in the last frame, adding to its mask. Returns whether it gained a mask's worth.
  bool reacquire(int k, const std::vector<Eigen::Vector3f>& seenElsewhere);
  // Object k prompted again in the last frame (clicked later, or an object that appears late):
  // its mask here is grown afresh from these points. Returns whether it was found.
  bool prompt(int k, const std::vector<Eigen::Vector2d>& clicks);
  bool lost(int k) const;
  const cv::Mat& labels() const { return lastLabels_; }

 private:
  struct Frame;
  Frame makeFrame(const cv::Mat& bgr, const cv::Mat& depthMm) const;
  cv::Mat segment(const Frame& frame, const std::vector<cv::Mat>& seedMasks, const std::vector<cv::Rect>& rois);
  bool grow(int k, const cv::Mat& seeds);  // adds to the last labels from seeds, in the last frame
  void updateCentres(const Frame& frame, const cv::Mat& labels, bool moving = false, int only = -1);
  void learnColours(const Frame& frame, const cv::Mat& labels, const cv::Mat& score);

  geometry::PinholeCamera camera_;
  int K_;
  SegmenterParams params_;
  std::vector<double> radii_;
  std::vector<std::optional<Eigen::Vector3f>> centres_;  // world, of each object's last mask
  std::vector<Eigen::Vector3f> velocities_;              // its motion over the last frame
  double reachScale_ = 1.0;                              // 2 while the first mask grows from the clicks
  std::optional<double> tableZ_;  // world z of the table top, from the first frame
  std::shared_ptr<const Frame> last_;
  cv::Mat lastGray_, lastLabels_, lastScore_;
  // Colour counts (Lab bins) of each object (its first frame and its recent
  // ones) and of everything else above the table, and the probabilities made from them.
  std::vector<std::vector<float>> objectAnchor_, objectRecent_, objectP_;
  std::vector<float> otherCounts_, otherP_;
};

}  // namespace hocap::detect
