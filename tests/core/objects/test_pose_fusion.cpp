// Multi-view object pose fusion: averaging noisy views, rejecting gross outliers, keeping the
// previous pose when the views are too few or too noisy, dropping invalid views, the previous
// pose as a RANSAC hypothesis, and rotation averaging near 180 degrees.
#include <QtTest>

#include <algorithm>
#include <limits>
#include <random>

#include "geometry/se3.h"
#include "objects/pose_fusion.h"

using namespace hocap;
using objects::FusionParams;
using objects::FusionStatus;
using Views = std::vector<std::optional<Eigen::Isometry3d>>;

namespace {

constexpr double kDeg = M_PI / 180;

Eigen::Vector3d randomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
}

// Uniform over SO(3): a normalised 4D Gaussian is uniform on the quaternion sphere.
Eigen::Matrix3d randomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  return Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
}

// The simulated FoundationPose error: an angle ~ N(0, deg) about a random axis, and
// N(0, mm) per axis of the translation.
Eigen::Isometry3d jitter(const Eigen::Isometry3d& pose, double deg, double mm, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  Eigen::Isometry3d p = pose;
  p.linear() = Eigen::AngleAxisd(deg * kDeg * g(rng), randomUnit(rng)).toRotationMatrix() * pose.linear();
  p.translation() += mm * 1e-3 * Eigen::Vector3d(g(rng), g(rng), g(rng));
  return p;
}

// A gross outlier as FoundationPose makes them when it loses track: any rotation, 3 cm away.
Eigen::Isometry3d grossOutlier(const Eigen::Isometry3d& pose, std::mt19937_64& rng) {
  Eigen::Isometry3d p = pose;
  p.linear() = randomRotation(rng) * pose.linear();
  p.translation() += 0.03 * randomUnit(rng);
  return p;
}

double rotErrDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) { return geometry::rotationAngle(a.linear(), b.linear()) / kDeg; }
double transErr(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) { return (a.translation() - b.translation()).norm(); }

Eigen::Isometry3d truthPose() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = geometry::rotationFromAxisAngle({0.4, -1.1, 0.7});
  t.translation() << 0.12, -0.05, 0.18;  // on the table, inside the work volume
  return t;
}

Eigen::Isometry3d rotatedAbout(const Eigen::Isometry3d& pose, const Eigen::Vector3d& axis, double deg) {
  Eigen::Isometry3d p = pose;
  p.linear() = Eigen::AngleAxisd(deg * kDeg, axis.normalized()).toRotationMatrix() * pose.linear();
  return p;
}

Eigen::Isometry3d shifted(const Eigen::Isometry3d& pose, const Eigen::Vector3d& by) {
  Eigen::Isometry3d p = pose;
  p.translation() += by;
  return p;
}

// Thresholds for views with the simulated detector's 3 deg / 5 mm error: two such views are up
// to about 10 deg and 3 cm apart, so the reference's 2 deg would let almost no two agree.
FusionParams paramsForDetectorNoise() {
  FusionParams p;
  p.rotation_threshold_deg = 10;
  p.translation_threshold_m = 0.03;
  return p;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

bool contains(const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); }

}  // namespace

class TestPoseFusion : public QObject {
  Q_OBJECT
 private slots:
  void averagingBeatsSingleViews();
  void grossOutliersExcluded();
  void majorityOfOutliersKeepsPrevious();
  void tooFewValidViews();
  void invalidViewsDropped();
  void previousPoseAsHypothesis();
  void limitedHypotheses();
  void consensusGrowsAroundItsAverage();
  void tiesGoToTheTighterConsensus();
  void rotationAveragingNear180Degrees();
  void continuousSymmetryViewsAgree();
  void discreteSymmetryViewsAgree();
};

// The point of fusing 8 views: the average of the consensus is better than one view. Over many
// seeded trials so that the medians, not one lucky draw, are compared.
void TestPoseFusion::averagingBeatsSingleViews() {
  std::mt19937_64 rng(20240601);
  const Eigen::Isometry3d truth = truthPose();
  std::vector<double> singleRot, singleTrans, fusedRot, fusedTrans;
  int fused = 0, allInliers = 0;
  const int trials = 300;
  for (int t = 0; t < trials; ++t) {
    Views views;
    for (int v = 0; v < 8; ++v) {
      views.push_back(jitter(truth, 3.0, 5.0, rng));
      singleRot.push_back(rotErrDeg(*views.back(), truth));
      singleTrans.push_back(transErr(*views.back(), truth));
    }
    const auto r = objects::fusePoses(views, std::nullopt, paramsForDetectorNoise());
    if (r.status != FusionStatus::Fused) continue;
    ++fused;
    if (r.inliers.size() == 8) ++allInliers;
    fusedRot.push_back(rotErrDeg(r.world_from_object, truth));
    fusedTrans.push_back(transErr(r.world_from_object, truth));
  }
  QCOMPARE(fused, trials);  // no outliers at all: every frame fuses
  QVERIFY2(allInliers > trials * 9 / 10, qPrintable(QString::number(allInliers)));
  // Averaging 8 independent errors divides them by about sqrt(8) ~ 2.8; ask for 2.
  const double sr = median(singleRot), fr = median(fusedRot), st = median(singleTrans), ft = median(fusedTrans);
  QVERIFY2(fr < sr / 2, qPrintable(QString("rotation: fused %1 deg, single %2 deg").arg(fr).arg(sr)));
  QVERIFY2(ft < st / 2, qPrintable(QString("translation: fused %1 m, single %2 m").arg(ft).arg(st)));
}

void TestPoseFusion::grossOutliersExcluded() {
  std::mt19937_64 rng(7);
  const Eigen::Isometry3d truth = truthPose();
  for (int t = 0; t < 50; ++t) {
    Views views;
    for (int v = 0; v < 8; ++v) views.push_back(jitter(truth, 3.0, 5.0, rng));
    const int bad1 = t % 8, bad2 = (t + 3) % 8;
    views[static_cast<std::size_t>(bad1)] = grossOutlier(truth, rng);
    views[static_cast<std::size_t>(bad2)] = grossOutlier(truth, rng);
    const auto r = objects::fusePoses(views, std::nullopt, paramsForDetectorNoise());
    QCOMPARE(r.status, FusionStatus::Fused);
    QCOMPARE(r.valid_views, 8);
    QVERIFY(!contains(r.inliers, bad1) && !contains(r.inliers, bad2));
    QVERIFY2(r.inliers.size() >= 5, r.reason.c_str());
    QCOMPARE(r.confidence, static_cast<double>(r.inliers.size()) / 8);
    // One outlier in the average would pull it by ~1/7 of a random rotation (> 10 deg).
    QVERIFY2(rotErrDeg(r.world_from_object, truth) < 3.0, qPrintable(QString::number(rotErrDeg(r.world_from_object, truth))));
    QVERIFY(transErr(r.world_from_object, truth) < 0.008);
  }
}

// 5 of 8 views lost, and the 3 good ones do not agree within the reference's 2 deg: the frame
// is noisy without a consensus, so the previous pose is kept, exactly.
void TestPoseFusion::majorityOfOutliersKeepsPrevious() {
  std::mt19937_64 rng(11);
  const Eigen::Isometry3d truth = truthPose();
  // 3 deg about three orthogonal axes: each pair is ~4.2 deg apart, more than 2 deg.
  Views views{rotatedAbout(truth, Eigen::Vector3d::UnitX(), 3), rotatedAbout(truth, Eigen::Vector3d::UnitY(), 3),
              rotatedAbout(truth, Eigen::Vector3d::UnitZ(), 3)};
  for (int v = 0; v < 5; ++v) views.push_back(grossOutlier(truth, rng));
  const Eigen::Isometry3d previous = shifted(truth, {0.004, 0, 0});

  const auto kept = objects::fusePoses(views, previous, FusionParams{});
  QCOMPARE(kept.status, FusionStatus::KeptPrevious);
  QVERIFY(kept.world_from_object.isApprox(previous, 0));
  QVERIFY(kept.inliers.empty());
  QCOMPARE(kept.confidence, 0.0);
  QCOMPARE(kept.valid_views, 8);
  QVERIFY2(kept.reason.find("noisy") != std::string::npos, kept.reason.c_str());

  const auto failed = objects::fusePoses(views, std::nullopt, FusionParams{});
  QCOMPARE(failed.status, FusionStatus::Failed);
  QVERIFY(failed.inliers.empty());

  // The same noisy frame where the 3 good views do agree: a consensus of min_views is trusted
  // even when most views are lost (the object is occluded in 5 cameras).
  views[1] = rotatedAbout(truth, Eigen::Vector3d::UnitY(), 0.5);
  views[2] = rotatedAbout(truth, Eigen::Vector3d::UnitZ(), 0.5);
  views[0] = rotatedAbout(truth, Eigen::Vector3d::UnitX(), 0.5);
  const auto fused = objects::fusePoses(views, previous, FusionParams{});
  QCOMPARE(fused.status, FusionStatus::Fused);
  QCOMPARE(fused.inliers, (std::vector<int>{0, 1, 2}));
  QVERIFY(rotErrDeg(fused.world_from_object, truth) < 0.35);  // the mean of the three is ~0.29 deg off
}

void TestPoseFusion::tooFewValidViews() {
  const Eigen::Isometry3d truth = truthPose();
  const Views views{std::nullopt, truth, std::nullopt, shifted(truth, {0.001, 0, 0}), std::nullopt};
  const auto failed = objects::fusePoses(views, std::nullopt, FusionParams{});
  QCOMPARE(failed.status, FusionStatus::Failed);
  QCOMPARE(failed.valid_views, 2);
  QVERIFY(failed.inliers.empty());
  QVERIFY2(failed.reason.find("3 missing") != std::string::npos, failed.reason.c_str());

  const Eigen::Isometry3d previous = shifted(truth, {0, 0.01, 0});
  const auto kept = objects::fusePoses(views, previous, FusionParams{});
  QCOMPARE(kept.status, FusionStatus::KeptPrevious);
  QVERIFY(kept.world_from_object.isApprox(previous, 0));

  // min_views is a parameter: two views are enough when asked for two.
  FusionParams two;
  two.min_views = 2;
  const auto fusedTwo = objects::fusePoses(views, std::nullopt, two);
  QCOMPARE(fusedTwo.status, FusionStatus::Fused);
  QCOMPARE(fusedTwo.inliers, (std::vector<int>{1, 3}));
  QVERIFY(transErr(fusedTwo.world_from_object, shifted(truth, {0.0005, 0, 0})) < 1e-12);

  QCOMPARE(objects::fusePoses({}, std::nullopt, FusionParams{}).status, FusionStatus::Failed);
}

// Poses outside the table volume, with NaN or infinity, or with a non-rotation block are not
// votes: here 5 such views agree with each other and would outvote the 3 good ones.
void TestPoseFusion::invalidViewsDropped() {
  const Eigen::Isometry3d truth = truthPose();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Eigen::Isometry3d withNan = truth, withInf = truth, scaled = truth, markerNoPose;
  withNan.translation().x() = nan;
  withInf.linear()(0, 1) = std::numeric_limits<double>::infinity();
  scaled.linear() *= 1.5;
  markerNoPose.matrix().setConstant(-1);  // some tools write an all -1 matrix for "no pose"
  const Eigen::Isometry3d off = shifted(truth, {0.8, 0, 0});  // x beyond the volume's 0.6 m
  const Views views{off, truth, off, shifted(truth, {0.002, 0, 0}), off, withNan, withInf, shifted(truth, {0, 0.002, 0}), scaled,
                    markerNoPose, off, off};
  const auto r = objects::fusePoses(views, std::nullopt, FusionParams{});
  QCOMPARE(r.status, FusionStatus::Fused);
  QCOMPARE(r.valid_views, 3);
  QCOMPARE(r.inliers, (std::vector<int>{1, 3, 7}));
  QVERIFY(transErr(r.world_from_object, truth) < 0.002);
  QVERIFY2(r.reason.find("5 outside the work volume") != std::string::npos, r.reason.c_str());
  QVERIFY2(r.reason.find("2 not finite") != std::string::npos, r.reason.c_str());
  QVERIFY2(r.reason.find("2 not rigid") != std::string::npos, r.reason.c_str());

  // Without the good views nothing valid is left.
  const Views onlyBad{off, withNan, off, scaled, off};
  QCOMPARE(objects::fusePoses(onlyBad, std::nullopt, FusionParams{}).status, FusionStatus::Failed);

  // The volume is a parameter: a larger table accepts the "off" poses.
  FusionParams wide;
  wide.volume.max.x() = 1.0;
  QCOMPARE(objects::fusePoses(onlyBad, std::nullopt, wide).inliers, (std::vector<int>{0, 2, 4}));
}

// Two clusters 4.8 cm apart (more than the 3 cm threshold), both 2.4 cm from the previous pose.
// No view agrees with the other cluster; the previous pose agrees with all 8 and so, as a
// hypothesis, gathers them into one consensus whose average lies between the clusters.
void TestPoseFusion::previousPoseAsHypothesis() {
  const Eigen::Isometry3d previous = truthPose();
  Views views;
  for (int v = 0; v < 4; ++v) views.push_back(shifted(previous, {0.024, 0.001 * v, 0}));
  for (int v = 0; v < 4; ++v) views.push_back(shifted(previous, {-0.024, 0.001 * v, 0}));

  const auto with = objects::fusePoses(views, previous, FusionParams{});
  QCOMPARE(with.status, FusionStatus::Fused);
  QCOMPARE(with.inliers.size(), std::size_t{8});
  QCOMPARE(with.confidence, 1.0);
  // The average of the views, not the previous pose itself: y is the views' mean 1.5 mm.
  QVERIFY(transErr(with.world_from_object, shifted(previous, {0, 0.0015, 0})) < 1e-9);

  const auto without = objects::fusePoses(views, std::nullopt, FusionParams{});
  QCOMPARE(without.status, FusionStatus::Fused);
  QCOMPARE(without.inliers.size(), std::size_t{4});

  // One view far from the previous pose (the object may have moved): the previous pose is no
  // hypothesis any more, and the larger cluster wins alone.
  views[7] = shifted(previous, {0, 0.1, 0});
  const auto moved = objects::fusePoses(views, previous, FusionParams{});
  QCOMPARE(moved.status, FusionStatus::Fused);
  QCOMPARE(moved.inliers, (std::vector<int>{0, 1, 2, 3}));
  QVERIFY(transErr(moved.world_from_object, shifted(previous, {0.024, 0.0015, 0})) < 1e-9);
}

// max_hypotheses limits the views tried as hypotheses, in view order.
void TestPoseFusion::limitedHypotheses() {
  std::mt19937_64 rng(3);
  const Eigen::Isometry3d truth = truthPose();
  Views views{grossOutlier(truth, rng)};
  for (int v = 0; v < 7; ++v) views.push_back(shifted(truth, {0.001 * v, 0, 0}));
  FusionParams p;
  p.max_hypotheses = 2;  // view 0 (lost) and view 1 (good)
  const auto r = objects::fusePoses(views, std::nullopt, p);
  QCOMPARE(r.status, FusionStatus::Fused);
  QCOMPARE(r.inliers, (std::vector<int>{1, 2, 3, 4, 5, 6, 7}));
  QVERIFY(transErr(r.world_from_object, shifted(truth, {0.003, 0, 0})) < 1e-12);
}

// Six views on a 2 cm ring around the truth, threshold 3 cm: a view agrees only with its two
// neighbours (2 cm; the next ones are 3.5 cm away), but the average of those three lies nearer
// the centre and agrees with more, until all six are in and the average is the centre. Without
// growing the consensus the result would be 1.3 cm off.
void TestPoseFusion::consensusGrowsAroundItsAverage() {
  const Eigen::Isometry3d truth = truthPose();
  Views views;
  for (int v = 0; v < 6; ++v) views.push_back(shifted(truth, 0.02 * Eigen::Vector3d(std::cos(v * M_PI / 3), std::sin(v * M_PI / 3), 0)));
  const auto r = objects::fusePoses(views, std::nullopt, FusionParams{});
  QCOMPARE(r.status, FusionStatus::Fused);
  QCOMPARE(r.inliers.size(), std::size_t{6});
  QVERIFY2(transErr(r.world_from_object, truth) < 1e-9, qPrintable(QString::number(transErr(r.world_from_object, truth))));
}

// Two consensus sets of 3, 10 cm apart; the loose one comes first. The tighter one (smaller
// summed error to its hypothesis) wins the tie.
void TestPoseFusion::tiesGoToTheTighterConsensus() {
  const Eigen::Isometry3d truth = truthPose();
  const Eigen::Isometry3d loose = shifted(truth, {0.1, 0, 0});
  const Views views{shifted(loose, {0, 0.01, 0}), loose, shifted(loose, {0, -0.01, 0}), truth, truth, shifted(truth, {0, 0, 0.0001})};
  const auto r = objects::fusePoses(views, std::nullopt, FusionParams{});
  QCOMPARE(r.status, FusionStatus::Fused);
  QCOMPARE(r.inliers, (std::vector<int>{3, 4, 5}));
  QVERIFY(transErr(r.world_from_object, truth) < 1e-4);
}

// Views at 179 and 181 deg about two axes either side of (1, -1, 0), i.e. near a half turn.
// Their quaternions straddle w = 0, and the two axes make Eigen's matrix-to-quaternion pick
// opposite signs of the vector part too, so q and -q both occur (also on purpose, through
// HO-Cap's xyzw files). The average must be the half turn about (1, -1, 0), not a blend of
// opposite quaternions.
void TestPoseFusion::rotationAveragingNear180Degrees() {
  const Eigen::Vector3d axes[] = {Eigen::Vector3d(1, -1.01, 0).normalized(), Eigen::Vector3d(1.01, -1, 0).normalized()};
  const Eigen::Vector3d position(0.05, 0.1, 0.2);
  Views views;
  for (int v = 0; v < 8; ++v) {
    const Eigen::Vector3d& axis = axes[v % 2];
    const double half = (v / 2 % 2 ? 181.0 : 179.0) * kDeg / 2;
    const double sign = v / 4 ? -1.0 : 1.0;  // the same rotation written as q or -q
    const double xyzwT[7] = {sign * std::sin(half) * axis.x(), sign * std::sin(half) * axis.y(), sign * std::sin(half) * axis.z(),
                             sign * std::cos(half), position.x(), position.y(), position.z()};
    views.push_back(geometry::fromXyzwT(std::span<const double, 7>(xyzwT, 7)));
  }
  const auto r = objects::fusePoses(views, std::nullopt, FusionParams{});
  QCOMPARE(r.status, FusionStatus::Fused);
  QCOMPARE(r.inliers.size(), std::size_t{8});
  const Eigen::Matrix3d expected = Eigen::AngleAxisd(M_PI, Eigen::Vector3d(1, -1, 0).normalized()).toRotationMatrix();
  const double errDeg = geometry::rotationAngle(r.world_from_object.linear(), expected) / kDeg;
  QVERIFY2(errDeg < 0.01, qPrintable(QString::number(errDeg)));
  QVERIFY(std::abs(r.world_from_object.linear().determinant() - 1) < 1e-12);
  QVERIFY((r.world_from_object.translation() - position).norm() < 1e-12);
}

// A bottle (continuous symmetry about its z): each view's tracker has settled on its own angle
// about the axis. Taken literally the views disagree; up to the symmetry they are one pose, and
// the fused pose takes the previous frame's angle, so that the track does not spin.
void TestPoseFusion::continuousSymmetryViewsAgree() {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  const Eigen::Isometry3d truth = truthPose();
  Views views;
  for (int v = 0; v < 8; ++v) {
    Eigen::Isometry3d spun = truth;
    spun.linear() = truth.linear() * Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    views.push_back(jitter(spun, 1.0, 2.0, rng));
  }
  FusionParams literal = paramsForDetectorNoise();
  const auto without = objects::fusePoses(views, std::nullopt, literal);
  QVERIFY2(without.inliers.size() < 4, qPrintable(QString::number(without.inliers.size())));

  FusionParams p = literal;
  p.symmetry = objects::parseSymmetry("continuous:z");
  const auto r = objects::fusePoses(views, std::nullopt, p);
  QCOMPARE(r.status, FusionStatus::Fused);
  QCOMPARE(r.inliers.size(), std::size_t{8});
  const double symErr = objects::symmetricAngle(r.world_from_object.linear(), truth.linear(), p.symmetry) / kDeg;
  QVERIFY2(symErr < 1.0, qPrintable(QString::number(symErr)));
  QVERIFY(transErr(r.world_from_object, truth) < 0.003);

  Eigen::Isometry3d previous = truth;
  previous.linear() = truth.linear() * Eigen::AngleAxisd(40 * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const auto withPrevious = objects::fusePoses(views, previous, p);
  QCOMPARE(withPrevious.status, FusionStatus::Fused);
  const double fromPrevious = rotErrDeg(withPrevious.world_from_object, previous);
  QVERIFY2(fromPrevious < 1.0, qPrintable(QString("%1 deg from the previous frame's pose").arg(fromPrevious)));
}

// A box seen as 2-fold about z: views half a turn apart agree, a view a quarter turn off is
// still an outlier (it is not one of the box's symmetries), and the average is not a blend.
void TestPoseFusion::discreteSymmetryViewsAgree() {
  std::mt19937_64 rng(5);
  const Eigen::Isometry3d truth = truthPose();
  const auto about = [&](double deg) {
    Eigen::Isometry3d t = truth;
    t.linear() = truth.linear() * Eigen::AngleAxisd(deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return jitter(t, 1.0, 2.0, rng);
  };
  Views views;
  for (int v = 0; v < 7; ++v) views.push_back(about(v % 2 ? 180.0 : 0.0));
  views.push_back(about(90.0));
  FusionParams p = paramsForDetectorNoise();
  p.symmetry = objects::parseSymmetry("discrete:z:2");
  const auto r = objects::fusePoses(views, std::nullopt, p);
  QCOMPARE(r.status, FusionStatus::Fused);
  QCOMPARE(r.inliers, (std::vector<int>{0, 1, 2, 3, 4, 5, 6}));
  const double symErr = objects::symmetricAngle(r.world_from_object.linear(), truth.linear(), p.symmetry) / kDeg;
  QVERIFY2(symErr < 1.0, qPrintable(QString::number(symErr)));
}

QTEST_GUILESS_MAIN(TestPoseFusion)
#include "test_pose_fusion.moc"
