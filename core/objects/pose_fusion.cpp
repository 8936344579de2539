#include "objects/pose_fusion.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "geometry/se3.h"

namespace hocap::objects {
namespace {

constexpr double kDegPerRad = 180.0 / M_PI;

struct Distance {
  double rot_deg = 0;
  double trans_m = 0;
};

Distance distance(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, const Symmetry& s) {
  return {symmetricAngle(b.linear(), a.linear(), s) * kDegPerRad, (a.translation() - b.translation()).norm()};
}

// Thresholds of zero or less would make every view disagree and the error below divide by
// zero; a tiny positive floor keeps "exactly equal poses agree" true.
double rotThreshold(const FusionParams& p) { return std::max(p.rotation_threshold_deg, 1e-12); }
double transThreshold(const FusionParams& p) { return std::max(p.translation_threshold_m, 1e-12); }

bool agrees(const Distance& d, const FusionParams& p) { return d.rot_deg <= rotThreshold(p) && d.trans_m <= transThreshold(p); }

// Rotation and translation errors in units of their thresholds, so that 1 deg and 1 cm are
// comparable; used only to break ties between hypotheses with as many inliers.
double normalisedError(const Distance& d, const FusionParams& p) { return d.rot_deg / rotThreshold(p) + d.trans_m / transThreshold(p); }

enum class Drop { Kept, NotFinite, NotRigid, OutsideVolume };

Drop check(const Eigen::Isometry3d& pose, const geometry::AlignedBox& volume) {
  if (!pose.matrix().allFinite()) return Drop::NotFinite;
  // A rotation block that is not orthonormal (a scaled matrix, or the all -1 "no pose" marker
  // some tools write) has no meaningful angle to compare; 1e-3 admits float round-off.
  const Eigen::Matrix3d r = pose.linear();
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-3 || r.determinant() < 0) return Drop::NotRigid;
  if (!volume.contains(pose.translation())) return Drop::OutsideVolume;
  return Drop::Kept;
}

// The average of the member poses: translations by their mean; rotations by the chordal L2
// mean, i.e. the sum of the rotation matrices projected back onto SO(3) with an SVD. Unlike
// averaging quaternion coefficients this needs no sign alignment (q and -q are the same
// rotation, which matters near 180 degrees) and is the rotation closest, in the Frobenius
// norm, to the members; for members within a few degrees of each other it equals the
// geodesic mean to second order. With a symmetry each member first becomes its equivalent
// closest to `reference` (the consensus' hypothesis), or two views of a bottle turned 180
// degrees about its axis would average to nonsense.
Eigen::Isometry3d averagePose(const std::vector<Eigen::Isometry3d>& poses, const std::vector<int>& members,
                              const Eigen::Matrix3d& reference, const Symmetry& s) {
  Eigen::Matrix3d sumR = Eigen::Matrix3d::Zero();
  Eigen::Vector3d sumT = Eigen::Vector3d::Zero();
  for (int m : members) {
    sumR += closestEquivalent(poses[static_cast<std::size_t>(m)].linear(), reference, s);
    sumT += poses[static_cast<std::size_t>(m)].translation();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sumR, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d fix = Eigen::Matrix3d::Identity();
  fix(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;  // a rotation, not a reflection
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = svd.matrixU() * fix * svd.matrixV().transpose();
  out.translation() = sumT / static_cast<double>(members.size());
  return out;
}

struct Consensus {
  std::vector<int> members;  // indices into the valid poses, ascending
  double error = 0;          // summed normalised error of the members to the hypothesis
};

Consensus consensusOf(const Eigen::Isometry3d& hypothesis, const std::vector<Eigen::Isometry3d>& poses, const FusionParams& p) {
  Consensus c;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Distance d = distance(hypothesis, poses[i], p.symmetry);
    if (!agrees(d, p)) continue;
    c.members.push_back(static_cast<int>(i));
    c.error += normalisedError(d, p);
  }
  return c;
}

bool better(const Consensus& a, const Consensus& b) {
  if (a.members.size() != b.members.size()) return a.members.size() > b.members.size();
  return a.error < b.error;
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double stddev(const std::vector<double>& v, double m) {
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size()));
}

// Outlier views, from the distribution of pairwise distances (the paper's noisy test). A pair
// is "far" when, in rotation or in translation,
//  - its distance exceeds mean + 2 sigma of all pairwise distances of that kind (the
//    reference's rule: the pair stands out of the frame's distribution), or
//  - its distance exceeds twice the agreement threshold: by the triangle inequality two such
//    views can never both agree with one hypothesis. This second rule is what makes the test
//    work at all with 8 views: mean + 2 sigma of a sample can exceed at most 20% of it
//    (Cantelli), and one bad view already spoils 7 of the 28 pairs, so gross outliers inflate
//    sigma until nothing stands out.
// A view is an outlier when it is far from more than half of the other views: one far pair
// only says that one of its two views is bad, a majority says which.
int countOutlierViews(const std::vector<Eigen::Isometry3d>& poses, const FusionParams& p) {
  const std::size_t n = poses.size();
  if (n < 2) return 0;
  std::vector<Distance> d(n * n);
  std::vector<double> rot, trans;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      d[i * n + j] = d[j * n + i] = distance(poses[i], poses[j], p.symmetry);
      rot.push_back(d[i * n + j].rot_deg);
      trans.push_back(d[i * n + j].trans_m);
    }
  const double rotMean = mean(rot), transMean = mean(trans);
  const double rotLimit = std::min(rotMean + 2 * stddev(rot, rotMean), 2 * rotThreshold(p));
  const double transLimit = std::min(transMean + 2 * stddev(trans, transMean), 2 * transThreshold(p));
  int outliers = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t far = 0;
    for (std::size_t j = 0; j < n; ++j)
      if (j != i && (d[i * n + j].rot_deg > rotLimit || d[i * n + j].trans_m > transLimit)) ++far;
    if (2 * far > n - 1) ++outliers;
  }
  return outliers;
}

}  // namespace

FusionResult fusePoses(const std::vector<std::optional<Eigen::Isometry3d>>& worldFromObject,
                       const std::optional<Eigen::Isometry3d>& previous, const FusionParams& p) {
  FusionResult result;
  std::ostringstream why;

  // 1. Valid views. A view outside the table's work volume is a tracker that has lost the
  //    object (the reference's validity test); NaNs come from degenerate estimates.
  std::vector<Eigen::Isometry3d> poses;
  std::vector<int> viewOf;  // valid pose index -> input view index
  int missing = 0, notFinite = 0, notRigid = 0, outside = 0;
  for (std::size_t v = 0; v < worldFromObject.size(); ++v) {
    if (!worldFromObject[v]) {
      ++missing;
      continue;
    }
    switch (check(*worldFromObject[v], p.volume)) {
      case Drop::NotFinite: ++notFinite; continue;
      case Drop::NotRigid: ++notRigid; continue;
      case Drop::OutsideVolume: ++outside; continue;
      case Drop::Kept: break;
    }
    poses.push_back(*worldFromObject[v]);
    viewOf.push_back(static_cast<int>(v));
  }
  const int n = static_cast<int>(poses.size());
  result.valid_views = n;
  why << n << " of " << worldFromObject.size() << " views valid";
  if (missing) why << ", " << missing << " missing";
  if (notFinite) why << ", " << notFinite << " not finite";
  if (notRigid) why << ", " << notRigid << " not rigid";
  if (outside) why << ", " << outside << " outside the work volume";

  const auto keepOrFail = [&](const std::string& cause) {
    why << "; " << cause;
    if (previous) {
      result.status = FusionStatus::KeptPrevious;
      result.world_from_object = *previous;
      why << ": kept the previous pose";
    } else {
      result.status = FusionStatus::Failed;
      why << ", no previous pose: failed";
    }
    result.reason = why.str();
    return result;
  };

  // 2. Too few views: a consensus of two could be two views wrong in the same way.
  if (n < std::max(p.min_views, 1)) return keepOrFail("fewer than " + std::to_string(std::max(p.min_views, 1)) + " valid views");

  // 3. Noisy frame: more than noisy_fraction of the views disagree with most of the others.
  const int outliers = countOutlierViews(poses, p);
  const bool noisy = outliers > p.noisy_fraction * n;

  // 4. Hypotheses: every valid view's pose, in view order (deterministic: the same input gives
  //    the same pose), at most max_hypotheses of them. The previous pose joins when every valid
  //    view agrees with it (the paper: "no significant pose change"); it then wins with all
  //    views as inliers unless a view hypothesis does as well with less error. It only ever
  //    chooses the consensus: the average is over this frame's views, so a still object does
  //    not drag the pose behind a moving one.
  const int numViewHypotheses = p.max_hypotheses > 0 ? std::min(p.max_hypotheses, n) : n;
  Consensus best;
  Eigen::Matrix3d bestHypothesis = poses.front().linear();
  bool fromPrevious = false;
  for (int h = 0; h < numViewHypotheses; ++h) {
    const Consensus c = consensusOf(poses[static_cast<std::size_t>(h)], poses, p);
    if (h == 0 || better(c, best)) best = c, bestHypothesis = poses[static_cast<std::size_t>(h)].linear();
  }
  if (previous) {
    const Consensus c = consensusOf(*previous, poses, p);
    if (static_cast<int>(c.members.size()) == n && better(c, best)) {
      best = c;
      bestHypothesis = previous->linear();
      fromPrevious = true;
    }
  }

  // 5. Local refinement (LO-RANSAC): the average of the consensus is closer to the truth than
  //    any single view, so views it agrees with join and the average is taken again, until the
  //    set stops changing. A smaller set is never taken: the average would have moved away from
  //    the views that chose it.
  Eigen::Isometry3d fused = averagePose(poses, best.members, bestHypothesis, p.symmetry);
  for (int round = 0; round < 5; ++round) {
    const Consensus c = consensusOf(fused, poses, p);
    if (c.members.size() <= best.members.size()) break;
    best = c;
    fused = averagePose(poses, best.members, fused.linear(), p.symmetry);
  }
  if (previous) fused.linear() = closestEquivalent(fused.linear(), previous->linear(), p.symmetry);

  const int agreeing = static_cast<int>(best.members.size());
  if (noisy) why << "; noisy: " << outliers << " outlier views";
  // 6. A noisy frame without a consensus of min_views is the paper's "skip the optimisation and
  //    use the previous pose". A frame that is not noisy but has a small consensus has views
  //    spread evenly wider than the thresholds: no view is worse than the others, so the best
  //    consensus is still the best estimate, with a low confidence that says so.
  if (noisy && agreeing < p.min_views)
    return keepOrFail("only " + std::to_string(agreeing) + " views agree");

  result.status = FusionStatus::Fused;
  result.world_from_object = fused;
  for (int m : best.members) result.inliers.push_back(viewOf[static_cast<std::size_t>(m)]);
  result.confidence = static_cast<double>(agreeing) / n;
  why << "; fused " << agreeing << " agreeing views" << (fromPrevious ? " (chosen by the previous pose)" : "");
  result.reason = why.str();
  return result;
}

}  // namespace hocap::objects
