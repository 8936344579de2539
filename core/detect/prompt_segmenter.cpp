#include "detect/prompt_segmenter.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace hocap::detect {
namespace {

// Lab bins: coarse in lightness (shading moves it), fine in the two colour axes, which tell a
// greyish object from skin and wood.
constexpr int kLBins = 8, kABins = 32;
constexpr int kHist = kLBins * kABins * kABins;

int binOf(const cv::Vec3b& lab) { return (lab[0] / 32) * kABins * kABins + (lab[1] / 8) * kABins + lab[2] / 8; }

// Colour counts of the masked pixels.
std::vector<float> counts(const cv::Mat& lab, const cv::Mat& mask) {
  std::vector<float> h(kHist, 0.f);
  for (int y = 0; y < lab.rows; ++y)
    for (int x = 0; x < lab.cols; ++x)
      if (mask.at<std::uint8_t>(y, x)) ++h[static_cast<std::size_t>(binOf(lab.at<cv::Vec3b>(y, x)))];
  return h;
}

// Memory with a half-life: counts of earlier frames fade by `keep` a frame.
void accumulate(std::vector<float>& into, const std::vector<float>& fresh, float keep) {
  if (into.empty()) into.assign(fresh.size(), 0.f);
  for (std::size_t i = 0; i < into.size(); ++i) into[i] = keep * into[i] + fresh[i];
}

// Probabilities with Laplace smoothing: an unseen colour is unlikely, not impossible.
std::vector<float> probabilities(const std::vector<float>& c) {
  double n = 0;
  for (float v : c) n += v;
  std::vector<float> p(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) p[i] = static_cast<float>((c[i] + 0.5) / (n + 0.5 * kHist));
  return p;
}

// The per-axis median: a few stray points do not move it.
Eigen::Vector3f medianPoint(std::array<std::vector<float>, 3>& axes) {
  Eigen::Vector3f c;
  for (int a = 0; a < 3; ++a) {
    auto& v = axes[static_cast<std::size_t>(a)];
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    c[a] = v[v.size() / 2];
  }
  return c;
}

}  // namespace

struct PromptSegmenter::Frame {
  cv::Mat gray, lab, depth;  // depth CV_16U mm
  cv::Mat z;                 // CV_32F camera-frame depth in m (0 invalid)
  cv::Mat world;             // CV_32FC3 world point of each valid pixel
  cv::Mat above;             // CV_8U: a valid point standing on the table top
};

std::vector<Eigen::Vector2d> carryClicks(const std::vector<Eigen::Vector2d>& clicks, const cv::Mat& clickedDepthMm,
                                         const geometry::PinholeCamera& clickedCamera, const cv::Mat& depthMm,
                                         const geometry::PinholeCamera& camera) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& c : clicks) {
    // The click's depth: the nearest valid pixel within 4 px (clicks land near edges too).
    double z = 0;
    for (int r = 0; r <= 4 && z == 0; ++r)
      for (int dy = -r; dy <= r && z == 0; ++dy)
        for (int dx = -r; dx <= r && z == 0; ++dx) {
          const int u = static_cast<int>(std::lround(c.x())) + dx, v = static_cast<int>(std::lround(c.y())) + dy;
          if (u >= 0 && v >= 0 && u < clickedDepthMm.cols && v < clickedDepthMm.rows) z = clickedDepthMm.at<std::uint16_t>(v, u) / 1000.0;
        }
    if (z == 0) continue;
    const auto p = camera.projectWorld(clickedCamera.unprojectWorld(c.x(), c.y(), z));
    if (!p || p->x() < 0 || p->y() < 0 || p->x() >= depthMm.cols || p->y() >= depthMm.rows) continue;
    const double seen = depthMm.at<std::uint16_t>(static_cast<int>(p->y()), static_cast<int>(p->x())) / 1000.0;
    if (seen > 0 && seen < p->z() - 0.015) continue;  // something stands in front of it here
    out.emplace_back(p->head<2>());
  }
  return out;
}

PromptSegmenter::PromptSegmenter(geometry::PinholeCamera camera, int numObjects, SegmenterParams params,
                                 std::vector<double> objectRadiiM)
    : camera_(std::move(camera)),
      K_(numObjects),
      params_(params),
      radii_(std::move(objectRadiiM)),
      centres_(static_cast<std::size_t>(numObjects)),
      velocities_(static_cast<std::size_t>(numObjects), Eigen::Vector3f::Zero()),
      objectAnchor_(static_cast<std::size_t>(numObjects)),
      objectRecent_(static_cast<std::size_t>(numObjects)),
      objectP_(static_cast<std::size_t>(numObjects)) {}

PromptSegmenter::Frame PromptSegmenter::makeFrame(const cv::Mat& bgr, const cv::Mat& depthMm) const {
  Frame fr;
  cv::cvtColor(bgr, fr.gray, cv::COLOR_BGR2GRAY);
  cv::cvtColor(bgr, fr.lab, cv::COLOR_BGR2Lab);
  fr.depth = depthMm;
  fr.z = cv::Mat::zeros(depthMm.size(), CV_32F);
  fr.above = cv::Mat::zeros(depthMm.size(), CV_8U);
  fr.world = cv::Mat::zeros(depthMm.size(), CV_32FC3);
  const Eigen::Matrix3d Kinv = camera_.K.inverse();
  for (int y = 0; y < depthMm.rows; ++y)
    for (int x = 0; x < depthMm.cols; ++x) {
      const double z = depthMm.at<std::uint16_t>(y, x) / 1000.0;
      if (z <= 0) continue;
      fr.z.at<float>(y, x) = static_cast<float>(z);
      const Eigen::Vector3d w = camera_.world_from_cam * (z * (Kinv * Eigen::Vector3d(x, y, 1)));
      fr.world.at<cv::Vec3f>(y, x) = cv::Vec3f(static_cast<float>(w.x()), static_cast<float>(w.y()), static_cast<float>(w.z()));
      if (w.z() > *tableZ_ + params_.table_clearance_m) fr.above.at<std::uint8_t>(y, x) = 1;
    }
  return fr;
}

cv::Mat PromptSegmenter::start(const cv::Mat& bgr, const cv::Mat& depthMm, const std::vector<std::vector<Eigen::Vector2d>>& seeds) {
  // The table top: the most common world height of the view's points (2 mm bins).
  {
    std::vector<int> bins(200, 0);
    const Eigen::Matrix3d Kinv = camera_.K.inverse();
    for (int y = 0; y < depthMm.rows; y += 2)
      for (int x = 0; x < depthMm.cols; x += 2) {
        const double z = depthMm.at<std::uint16_t>(y, x) / 1000.0;
        if (z <= 0) continue;
        const Eigen::Vector3d w = camera_.world_from_cam * (z * (Kinv * Eigen::Vector3d(x, y, 1)));
        const int b = static_cast<int>(std::floor((w.z() + 0.1) / 0.002));
        if (b >= 0 && b < 200) ++bins[static_cast<std::size_t>(b)];
      }
    const auto peak = std::max_element(bins.begin(), bins.end()) - bins.begin();
    tableZ_ = (static_cast<double>(peak) + 0.5) * 0.002 - 0.1;
  }
  last_ = std::make_shared<const Frame>(makeFrame(bgr, depthMm));
  const Frame& fr = *last_;
  std::vector<cv::Mat> seedMasks;
  std::vector<cv::Rect> rois;
  for (int k = 0; k < K_; ++k) {
    cv::Mat m = cv::Mat::zeros(depthMm.size(), CV_8U);
    if (k < static_cast<int>(seeds.size()))
      for (const auto& s : seeds[static_cast<std::size_t>(k)]) cv::circle(m, cv::Point(static_cast<int>(s.x()), static_cast<int>(s.y())), 3, 1, -1);
    seedMasks.push_back(m & fr.above);
    rois.emplace_back(0, 0, depthMm.cols, depthMm.rows);
  }
  // The clicks' centre bounds the first mask, by the object's whole diameter (two clicks at one
  // end of a long object are not its centre); the second pass is bounded by the mask's centre.
  reachScale_ = 2.0;
  updateCentres(fr, [&] {
    cv::Mat l = cv::Mat::zeros(depthMm.size(), CV_8U);
    for (int k = 0; k < K_; ++k) l.setTo(k + 1, seedMasks[static_cast<std::size_t>(k)]);
    return l;
  }());
  cv::Mat labels = segment(fr, seedMasks, rois);
  reachScale_ = 1.0;
  centres_.assign(static_cast<std::size_t>(K_), std::nullopt);
  updateCentres(fr, labels);
  learnColours(fr, labels, lastScore_);
  // Again with the colours just learnt: thin parts that depth alone cut off (a leg lower
  // than the body) join where they are coloured like the object.
  for (int k = 0; k < K_; ++k) seedMasks[static_cast<std::size_t>(k)] = labels == k + 1;
  labels = segment(fr, seedMasks, rois);
  updateCentres(fr, labels);
  learnColours(fr, labels, lastScore_);
  lastGray_ = fr.gray;
  lastLabels_ = labels;
  return labels.clone();  // reacquire() later adds to lastLabels_, not to what the caller holds
}

cv::Mat PromptSegmenter::next(const cv::Mat& bgr, const cv::Mat& depthMm) {
  last_ = std::make_shared<const Frame>(makeFrame(bgr, depthMm));
  const Frame& fr = *last_;
  // The last masks moved by the optical flow (backward: where each pixel came from), computed
  // only around them.
  const cv::Rect image(0, 0, depthMm.cols, depthMm.rows);
  cv::Rect around;
  std::vector<cv::Rect> boxes(static_cast<std::size_t>(K_));
  for (int k = 0; k < K_; ++k) {
    std::vector<cv::Point> pts;
    cv::findNonZero(lastLabels_ == k + 1, pts);
    if (pts.empty()) continue;
    boxes[static_cast<std::size_t>(k)] = cv::boundingRect(pts);
    around = around.area() ? (around | boxes[static_cast<std::size_t>(k)]) : boxes[static_cast<std::size_t>(k)];
  }
  cv::Mat moved = cv::Mat::zeros(depthMm.size(), CV_8U);
  if (around.area()) {
    const int m = params_.roi_margin_px;
    const cv::Rect roi = cv::Rect(around.x - m, around.y - m, around.width + 2 * m, around.height + 2 * m) & image;
    cv::Mat flow;
    cv::calcOpticalFlowFarneback(fr.gray(roi), lastGray_(roi), flow, 0.5, 3, 15, 3, 5, 1.2, 0);
    cv::Mat mapX(roi.size(), CV_32F), mapY(roi.size(), CV_32F);
    for (int y = 0; y < roi.height; ++y)
      for (int x = 0; x < roi.width; ++x) {
        const auto f = flow.at<cv::Vec2f>(y, x);
        mapX.at<float>(y, x) = static_cast<float>(x + roi.x) + f[0];
        mapY.at<float>(y, x) = static_cast<float>(y + roi.y) + f[1];
      }
    cv::Mat warped;
    cv::remap(lastLabels_, warped, mapX, mapY, cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
    warped.copyTo(moved(roi));
  }
  std::vector<cv::Mat> seedMasks;
  std::vector<cv::Rect> rois;
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * params_.seed_erosion_px + 1, 2 * params_.seed_erosion_px + 1));
  for (int k = 0; k < K_; ++k) {
    const cv::Mat above255 = fr.above * 255;
    cv::Mat m = moved == k + 1, core;  // 0 / 255
    cv::erode(m, core, kernel);
    core &= above255;
    if (cv::countNonZero(core) == 0) core = m & above255;
    seedMasks.push_back(core / 255);
    const cv::Rect b = boxes[static_cast<std::size_t>(k)];
    const int mg = params_.roi_margin_px;
    rois.push_back(b.area() ? (cv::Rect(b.x - mg, b.y - mg, b.width + 2 * mg, b.height + 2 * mg) & image) : cv::Rect());
  }
  cv::Mat labels = segment(fr, seedMasks, rois);
  updateCentres(fr, labels, true);
  learnColours(fr, labels, lastScore_);
  lastGray_ = fr.gray;
  lastLabels_ = labels;
  return labels.clone();  // reacquire() later adds to lastLabels_, not to what the caller holds
}

cv::Mat PromptSegmenter::segment(const Frame& fr, const std::vector<cv::Mat>& seedMasks, const std::vector<cv::Rect>& rois) {
  const int W = fr.depth.cols, H = fr.depth.rows;
  cv::Mat labels = cv::Mat::zeros(H, W, CV_8U);
  cv::Mat& score = lastScore_;  // the colour ratio of the label a pixel got
  score = cv::Mat::zeros(H, W, CV_32F);
  const bool haveColours = !otherP_.empty();
  const auto ratio = [&](int k, int x, int y) {
    if (!haveColours || objectP_[static_cast<std::size_t>(k)].empty()) return 1.0f;
    const auto b = static_cast<std::size_t>(binOf(fr.lab.at<cv::Vec3b>(y, x)));
    const float po = objectP_[static_cast<std::size_t>(k)][b], pn = otherP_[b];
    return po / (po + pn);
  };
  const auto thr = static_cast<float>(params_.min_object_likelihood_ratio);
  for (int k = 0; k < K_; ++k) {
    const cv::Rect roi = rois[static_cast<std::size_t>(k)];
    if (roi.area() == 0) continue;
    const auto& centre = centres_[static_cast<std::size_t>(k)];
    const bool bounded = centre && static_cast<std::size_t>(k) < radii_.size();
    const float reach = bounded ? static_cast<float>(reachScale_ * params_.radius_slack * radii_[static_cast<std::size_t>(k)] + params_.motion_per_frame_m) : 0.f;
    const auto within = [&](cv::Point q) {
      if (!bounded) return true;
      const cv::Vec3f w = fr.world.at<cv::Vec3f>(q);
      return (Eigen::Vector3f(w[0], w[1], w[2]) - (*centre + velocities_[static_cast<std::size_t>(k)])).norm() <= reach;
    };
    cv::Mat grown = cv::Mat::zeros(H, W, CV_8U);
    std::deque<cv::Point> queue;
    for (int y = roi.y; y < roi.y + roi.height; ++y)
      for (int x = roi.x; x < roi.x + roi.width; ++x)
        if (seedMasks[static_cast<std::size_t>(k)].at<std::uint8_t>(y, x) && within({x, y})) grown.at<std::uint8_t>(y, x) = 1, queue.emplace_back(x, y);
    // Growth over the table-top points, through neighbours continuous in depth and coloured
    // more like this object than like the rest (hands, arms).
    while (!queue.empty()) {
      const cv::Point p = queue.front();
      queue.pop_front();
      const float zp = fr.z.at<float>(p);
      for (const cv::Point d : {cv::Point(1, 0), cv::Point(-1, 0), cv::Point(0, 1), cv::Point(0, -1)}) {
        const cv::Point q = p + d;
        if (!roi.contains(q) || grown.at<std::uint8_t>(q) || !fr.above.at<std::uint8_t>(q)) continue;
        const float zq = fr.z.at<float>(q);
        // A confident colour bridges a larger depth step (a limb meeting the body).
        const float r = ratio(k, q.x, q.y);
        if (r < thr || !within(q)) continue;
        const double step = (params_.depth_step_m + 0.01 * zp) * (haveColours && r >= params_.confident_likelihood_ratio ? params_.confident_step_factor : 1.0);
        if (std::abs(zq - zp) > step) continue;
        grown.at<std::uint8_t>(q) = 1;
        queue.push_back(q);
      }
    }
    // Depth holes at the object's edges take the label of an adjacent pixel if coloured so.
    cv::Mat near;
    cv::dilate(grown, near, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
    for (int y = roi.y; y < roi.y + roi.height; ++y)
      for (int x = roi.x; x < roi.x + roi.width; ++x) {
        const bool hole = fr.depth.at<std::uint16_t>(y, x) == 0 && near.at<std::uint8_t>(y, x);
        if (!grown.at<std::uint8_t>(y, x) && !(hole && ratio(k, x, y) >= thr)) continue;
        const float r = ratio(k, x, y);
        auto& l = labels.at<std::uint8_t>(y, x);
        if (l == 0 || r > score.at<float>(y, x)) l = static_cast<std::uint8_t>(k + 1), score.at<float>(y, x) = r;
      }
  }
  return labels;
}

std::vector<Eigen::Vector3f> PromptSegmenter::objectPoints(int k, int step) const {
  std::vector<Eigen::Vector3f> out;
  if (!last_) return out;
  for (int y = 0; y < lastLabels_.rows; y += step)
    for (int x = 0; x < lastLabels_.cols; x += step)
      if (lastLabels_.at<std::uint8_t>(y, x) == k + 1 && last_->z.at<float>(y, x) > 0) {
        const cv::Vec3f w = last_->world.at<cv::Vec3f>(y, x);
        out.emplace_back(w[0], w[1], w[2]);
      }
  return out;
}

bool PromptSegmenter::lost(int k) const { return cv::countNonZero(lastLabels_ == k + 1) < params_.lost_below_px; }

bool PromptSegmenter::reacquire(int k, const std::vector<Eigen::Vector3f>& seenElsewhere) {
  if (!last_) return false;
  const Frame& fr = *last_;
  cv::Mat seeds = cv::Mat::zeros(fr.depth.size(), CV_8U);
  int n = 0;
  for (const auto& p : seenElsewhere) {
    const auto q = camera_.projectWorld(p.cast<double>());
    if (!q) continue;
    const int u = static_cast<int>(q->x()), v = static_cast<int>(q->y());
    if (u < 0 || v < 0 || u >= fr.depth.cols || v >= fr.depth.rows || !fr.above.at<std::uint8_t>(v, u)) continue;
    // Seen here too: this view's surface is where the other view's point is (not a hand in front).
    if (std::abs(fr.z.at<float>(v, u) - static_cast<float>(q->z())) > params_.depth_step_m + 0.005f) continue;
    if (lastLabels_.at<std::uint8_t>(v, u) != 0) continue;  // another object's
    n += seeds.at<std::uint8_t>(v, u) == 0;
    seeds.at<std::uint8_t>(v, u) = 1;
  }
  if (n < params_.reacquire_min_seeds) return false;
  // The centre the other views agree on bounds the new mask.
  std::array<std::vector<float>, 3> axes;
  for (const auto& p : seenElsewhere)
    for (int a = 0; a < 3; ++a) axes[static_cast<std::size_t>(a)].push_back(p[a]);
  centres_[static_cast<std::size_t>(k)] = medianPoint(axes);
  return grow(k, seeds);
}

bool PromptSegmenter::prompt(int k, const std::vector<Eigen::Vector2d>& clicks) {
  if (!last_ || clicks.empty()) return false;
  const Frame& fr = *last_;
  // New clicks replace what this view had of the object.
  lastLabels_.setTo(0, lastLabels_ == k + 1);
  cv::Mat seeds = cv::Mat::zeros(fr.depth.size(), CV_8U);
  for (const auto& c : clicks) cv::circle(seeds, cv::Point(static_cast<int>(c.x()), static_cast<int>(c.y())), 3, 1, -1);
  seeds &= fr.above;
  if (cv::countNonZero(seeds) == 0) return false;
  cv::Mat seedLabels = cv::Mat::zeros(fr.depth.size(), CV_8U);
  seedLabels.setTo(k + 1, seeds);
  centres_[static_cast<std::size_t>(k)].reset();
  updateCentres(fr, seedLabels, false, k);
  reachScale_ = 2.0;  // clicks are not the centre: as in start()
  const bool found = grow(k, seeds);
  reachScale_ = 1.0;
  return found;
}

bool PromptSegmenter::grow(int k, const cv::Mat& seeds) {
  const Frame& fr = *last_;
  std::vector<cv::Mat> seedMasks(static_cast<std::size_t>(K_), cv::Mat::zeros(fr.depth.size(), CV_8U));
  std::vector<cv::Rect> rois(static_cast<std::size_t>(K_));
  seedMasks[static_cast<std::size_t>(k)] = seeds;
  rois[static_cast<std::size_t>(k)] = cv::Rect(0, 0, fr.depth.cols, fr.depth.rows);
  const cv::Mat keptScore = lastScore_.clone();
  const cv::Mat found = segment(fr, seedMasks, rois);
  lastScore_ = keptScore;
  const cv::Mat fresh = (found == k + 1) & (lastLabels_ == 0);
  lastLabels_.setTo(k + 1, fresh);
  // Its centre as this view now sees it, with no motion: another view's median differs from
  // this view's by the viewpoint, which is no motion.
  const auto before = centres_[static_cast<std::size_t>(k)];
  centres_[static_cast<std::size_t>(k)].reset();
  updateCentres(fr, lastLabels_, false, k);
  if (!centres_[static_cast<std::size_t>(k)]) centres_[static_cast<std::size_t>(k)] = before;
  velocities_[static_cast<std::size_t>(k)].setZero();
  return cv::countNonZero(fresh) >= params_.lost_below_px;
}

void PromptSegmenter::updateCentres(const Frame& fr, const cv::Mat& labels, bool moving, int only) {
  // The median point of each mask: a few stray pixels do not move it. An object with no mask
  // keeps its last centre.
  for (int k = 0; k < K_; ++k) {
    if (only >= 0 && k != only) continue;
    std::array<std::vector<float>, 3> axes;
    for (int y = 0; y < labels.rows; ++y)
      for (int x = 0; x < labels.cols; ++x)
        if (labels.at<std::uint8_t>(y, x) == k + 1 && fr.z.at<float>(y, x) > 0) {
          const cv::Vec3f w = fr.world.at<cv::Vec3f>(y, x);
          for (int a = 0; a < 3; ++a) axes[static_cast<std::size_t>(a)].push_back(w[a]);
        }
    if (axes[0].empty()) continue;
    const Eigen::Vector3f c = medianPoint(axes);
    // Where it is heading: the last frame's motion, once it has a frame to compare with (a
    // carried object moves further than the bound's slack in a frame).
    auto& velocity = velocities_[static_cast<std::size_t>(k)];
    const auto& previous = centres_[static_cast<std::size_t>(k)];
    velocity = moving && previous ? Eigen::Vector3f(c - *previous) : Eigen::Vector3f::Zero();
    if (velocity.norm() > params_.max_motion_per_frame_m) velocity *= static_cast<float>(params_.max_motion_per_frame_m / velocity.norm());
    centres_[static_cast<std::size_t>(k)] = c;
  }
}

void PromptSegmenter::learnColours(const Frame& fr, const cv::Mat& labels, const cv::Mat& score) {
  // An object's colours: those of the first frame, which the prompts vouch for and which no
  // hand touches yet, never fade; later frames add only their confident pixels and fade, so a
  // few wrong pixels of one frame cannot teach the object the hand's colour.
  constexpr float kObjectKeep = 0.95f;
  for (int k = 0; k < K_; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    cv::Mat core;
    cv::erode(labels == k + 1, core, cv::Mat());
    if (objectAnchor_[ku].empty()) {
      if (cv::countNonZero(core) < 30) continue;
      objectAnchor_[ku] = counts(fr.lab, core);
      for (auto& v : objectAnchor_[ku]) v /= 1 - kObjectKeep;  // as heavy as the recent frames together
    } else {
      core &= score >= params_.confident_likelihood_ratio;
      accumulate(objectRecent_[ku], counts(fr.lab, core), kObjectKeep);
    }
    std::vector<float> c = objectAnchor_[ku];
    if (!objectRecent_[ku].empty())
      for (std::size_t i = 0; i < c.size(); ++i) c[i] += objectRecent_[ku][i];
    objectP_[ku] = probabilities(c);
  }
  // Everything else on the table top, away from the objects' rims (a rim pixel lost once must
  // not become "other"), with a long memory: the hand seen before it grasps stays "other"
  // while it holds the object and is excluded here.
  constexpr float kOtherKeep = 0.995f;
  cv::Mat nearObjects;
  cv::dilate(labels > 0, nearObjects, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(15, 15)));
  const cv::Mat other = (nearObjects == 0) & (fr.above * 255);
  if (cv::countNonZero(other) >= 30) {
    accumulate(otherCounts_, counts(fr.lab, other), kOtherKeep);
    otherP_ = probabilities(otherCounts_);
  }
}

}  // namespace hocap::detect
