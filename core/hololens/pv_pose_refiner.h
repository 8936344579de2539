#pragma once
// HoloLens PV camera pose refinement. The head-tracked PV poses of a HoloLens recording are a
// centimetre and a degree off, independently per frame; the annotated scene (objects and hands
// at their refined poses) is known. Per frame the scene is rendered into the PV view at the
// current pose, its occluding contour is back-projected with the rendered depth and pulled onto
// the PV evidence (the boundary of the SAM2 object mask, and the edges of the colour image),
// solved as a 6-DoF Gauss-Newton update tied to a prior from the smoothed raw trajectory; a few
// render -> match -> solve rounds. The refined trajectory is smoothed again over time.
#include <Eigen/Geometry>
#include <atomic>
#include <functional>
#include <limits>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "geometry/pinhole_camera.h"
#include "geometry/rasterizer.h"

namespace hocap::hololens {

struct PvRefineParams {
  double scale = 0.5;          // matching resolution relative to the PV image
  int rounds = 3;              // render -> match -> solve
  int iterations = 4;          // Gauss-Newton steps per round (the contour stays fixed)
  double mask_sigma_px = 1.5;  // full-resolution px: a contour point's distance to the mask boundary
  double edge_sigma_px = 3.0;  // ... to the nearest image edge (texture edges make it noisier)
  double huber_px = 2.0;       // full-resolution px, robust loss on both
  double gate_px = 24.0;       // contour points farther than this from any evidence are left out
  int max_points_per_label = 400;
  int min_points = 40;         // fewer visible contour points: the frame keeps its prior pose
  // How far the smoothed raw trajectory is from the truth (the prior of each frame's solve).
  double prior_rot_deg = 0.4;
  double prior_trans_m = 0.005;
  // Robust local quadratic fit over time: frames each side, Gaussian width in frames.
  int smooth_radius = 8;
  double smooth_sigma = 4.0;
  // The second smoothing, of the refined poses, takes out the matching's own noise (mask
  // boundary jitter, texture edges); narrower than the first, so that head motion is kept.
  // On synth_a it halves the remaining error (0.40 -> 0.26 deg, 6.3 -> 3.7 mm with the
  // estimated scene).
  int final_smooth_radius = 6;
  double final_smooth_sigma = 3.0;
  // Residuals of a frame after which the robust smoothing gives it no weight.
  double outlier_rot_deg = 3.0;
  double outlier_trans_m = 0.04;
  double canny_low = 30, canny_high = 90;
};

// What the refiner sees of one PV frame; an empty Mat is a missing file.
struct PvEvidence {
  cv::Mat color;  // CV_8UC3 BGR, full PV size
  cv::Mat mask;   // CV_8UC1 SAM2 layout: 0 background, object index + 1
};

// Draws frame `frame` of the annotated scene (label values as in label files: objects 1..K,
// 5 right hand, 6 left hand) into a cleared rasteriser. Called from several threads at once.
using SceneDrawFn = std::function<void(geometry::Rasterizer&, int frame)>;
using EvidenceFn = std::function<PvEvidence(int frame)>;

struct PvFrameResult {
  Eigen::Isometry3d world_from_cam = Eigen::Isometry3d::Identity();
  bool refined = false;  // false: the prior (the smoothed raw pose) stands, see `reason`
  std::string reason;
  static constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  // Rendered objects against the SAM2 mask (IoU over the object labels), and the mean
  // distance of the rendered contour to the nearest image edge (full-resolution px): at the
  // raw pose, and (set by refine()) at the final, smoothed pose.
  double iou_before = kNone, iou_after = kNone;
  double edge_px_before = kNone, edge_px_after = kNone;
  int contour_points = 0;
};

class PvPoseRefiner {
 public:
  // `pv`: the PV camera's K and image size (its pose is ignored).
  explicit PvPoseRefiner(geometry::PinholeCamera pv, PvRefineParams params = {});

  // One frame, solved from the smoothed prior and tied to it; the raw head-tracker pose is only
  // measured (iou_before, edge_px_before).
  PvFrameResult refineFrame(const Eigen::Isometry3d& worldFromCamRaw, const Eigen::Isometry3d& worldFromCamPrior, const PvEvidence& evidence,
                            const SceneDrawFn& draw, int frame) const;

  // Frames [begin, end) of a trajectory whose raw poses are `raw` (all frames, any of them
  // invalid: NaN or not a rotation); `raw` outside the range only steadies the smoothing.
  // Results are indexed by frame - begin and do not depend on `threads`.
  std::vector<PvFrameResult> refine(const std::vector<Eigen::Isometry3d>& raw, int begin, int end, const EvidenceFn& evidence,
                                    const SceneDrawFn& draw, int threads, const std::function<void(int, int)>& progress = {},
                                    const std::atomic<bool>* cancel = nullptr) const;

  // Robust smoothing of a trajectory over time: a local quadratic fit per frame (rotation in
  // the tangent space of the frame's own pose, so a quaternion's sign never matters), with
  // Gaussian weights, `weights` per frame (0: unknown, filled from the neighbours), and
  // frames far from the fit given no weight. Frames without any valid neighbour stay as they
  // are (nothing if they were invalid too).
  static std::vector<std::optional<Eigen::Isometry3d>> smooth(const std::vector<std::optional<Eigen::Isometry3d>>& poses,
                                                              const std::vector<double>& weights, int radius, double sigma,
                                                              double outlierRotRad, double outlierTransM);

  const PvRefineParams& params() const { return params_; }

 private:
  geometry::PinholeCamera pv_;
  PvRefineParams params_;
};

// A usable pose: finite, with an orthonormal right-handed rotation.
bool validPose(const Eigen::Isometry3d& worldFromCam);

}  // namespace hocap::hololens
