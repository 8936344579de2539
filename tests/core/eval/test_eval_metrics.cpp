// The measures of core/eval on cases with known answers: ADD and ADD-S, the AUC integral, pose
// errors, PCK's box normalisation, the keypoints' farthest-point sampling, the robust scale.
#include <QtTest>

#include "eval/hand_metrics.h"
#include "eval/object_keypoints.h"
#include "eval/pose_metrics.h"
#include "eval/self_consistency.h"

using namespace hocap;

class TestEvalMetrics : public QObject {
  Q_OBJECT
 private slots:
  void addIsTheMeanPointDistance();
  void addsForgivesSymmetry();
  void aucIntegratesTheAccuracyCurve();
  void poseErrors();
  void pckNormalisesByTheTrueBox();
  void farthestPointsSpreadOverTheMesh();
  void robustScaleIgnoresOutliers();
};

namespace {
// A ring of points about z: symmetric under rotations by multiples of 2 pi / n.
std::vector<Eigen::Vector3d> ring(int n, double r) {
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i) p.emplace_back(r * std::cos(2 * M_PI * i / n), r * std::sin(2 * M_PI * i / n), 0);
  return p;
}
}  // namespace

void TestEvalMetrics::addIsTheMeanPointDistance() {
  const auto pts = ring(12, 0.05);
  Eigen::Isometry3d gt = Eigen::Isometry3d::Identity(), est = gt;
  QCOMPARE(eval::addError(pts, est, gt), 0.0);
  est.translation() = Eigen::Vector3d(0.003, 0.004, 0);
  QVERIFY(std::abs(eval::addError(pts, est, gt) - 0.005) < 1e-12);
  // A quarter turn moves every ring point by r * sqrt(2).
  est = Eigen::Isometry3d(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  QVERIFY(std::abs(eval::addError(pts, est, gt) - 0.05 * std::sqrt(2.0)) < 1e-12);
}

void TestEvalMetrics::addsForgivesSymmetry() {
  const auto pts = ring(12, 0.05);
  const Eigen::Isometry3d gt = Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d est(Eigen::AngleAxisd(2 * M_PI / 12 * 3, Eigen::Vector3d::UnitZ()));
  QVERIFY(eval::addError(pts, est, gt) > 0.04);
  QVERIFY(eval::addsError(pts, est, gt) < 1e-12);
  const auto sub = eval::modelSubsample(std::vector<Eigen::Vector3f>(1000, Eigen::Vector3f::Zero()), 300);
  QVERIFY(sub.size() <= 300 && sub.size() >= 250);
}

void TestEvalMetrics::aucIntegratesTheAccuracyCurve() {
  // All errors 0: 100%; all 0.05 m: correct for half the thresholds; beyond 0.1: 0.
  QCOMPARE(eval::accuracyAuc({0, 0, 0}), 100.0);
  QVERIFY(std::abs(eval::accuracyAuc({0.05, 0.05}) - 50.0) < 1e-9);
  QCOMPARE(eval::accuracyAuc({0.2, 1e9}), 0.0);
  QVERIFY(std::abs(eval::accuracyAuc({0.0, 0.2}) - 50.0) < 1e-9);
  QVERIFY(std::abs(eval::accuracyAuc({0.025, 0.075}) - 50.0) < 1e-9);
}

void TestEvalMetrics::poseErrors() {
  const Eigen::Isometry3d a = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d b(Eigen::AngleAxisd(10 * M_PI / 180, Eigen::Vector3d(1, 1, 0).normalized()));
  b.translation() = Eigen::Vector3d(0, 0, 0.002);
  QVERIFY(std::abs(eval::rotationErrorDeg(b, a) - 10) < 1e-9);
  QVERIFY(std::abs(eval::translationError(b, a) - 0.002) < 1e-12);
}

void TestEvalMetrics::pckNormalisesByTheTrueBox() {
  // A 100 x 50 px hand; one joint 6 px off in x (0.06 of the width), one 3 px in y (0.06).
  std::vector<std::optional<Eigen::Vector2d>> truth(21), est(21);
  for (int i = 0; i < 21; ++i) truth[static_cast<std::size_t>(i)] = Eigen::Vector2d(100 + 5 * i, 200 + 2.5 * i);
  est = truth;
  *est[3] += Eigen::Vector2d(6, 0);
  *est[4] += Eigen::Vector2d(0, 3);
  est[5].reset();  // missing: left out
  const auto d = eval::normalisedJointDistances(est, truth);
  QCOMPARE(d.size(), std::size_t(20));
  eval::PckCounter pck;
  pck.add(d);
  QVERIFY(std::abs(pck.pck(0.05) - 18.0 / 20) < 1e-12);
  QCOMPARE(pck.pck(0.10), 1.0);
  // No box: nothing to normalise by.
  std::vector<std::optional<Eigen::Vector2d>> one(21);
  one[0] = Eigen::Vector2d(1, 1);
  QVERIFY(eval::normalisedJointDistances(one, one).empty());
}

void TestEvalMetrics::farthestPointsSpreadOverTheMesh() {
  // The 8 corners of a cube among many inner points are the 8 farthest-spread points (an inner
  // point is half a diagonal, 0.87 sides, from every corner: closer than the next corner).
  std::vector<Eigen::Vector3f> v;
  for (int i = 0; i < 500; ++i) {
    const double t = i;
    v.emplace_back(0.01f * static_cast<float>(std::sin(t)), 0.01f * static_cast<float>(std::cos(t * 0.7)), 0.01f * static_cast<float>(std::sin(t * 1.3)));
  }
  for (int c = 0; c < 8; ++c) v.emplace_back(c & 1 ? 0.05f : -0.05f, c & 2 ? 0.05f : -0.05f, c & 4 ? 0.05f : -0.05f);
  const auto k = eval::farthestPointSample(v, 8);
  QCOMPARE(k.size(), std::size_t(8));
  for (const auto& p : k) QVERIFY2(std::abs(std::abs(p.x()) - 0.05) < 1e-6 && std::abs(std::abs(p.z()) - 0.05) < 1e-6, "a corner");
  QCOMPARE(eval::farthestPointSample(v, 8), k);  // deterministic
}

void TestEvalMetrics::robustScaleIgnoresOutliers() {
  // 0.9 and 1.1 about a median of 1.0: every deviation 0.1 but the median's own.
  std::vector<double> v(101, 1.0);
  for (int i = 0; i < 100; ++i) v[static_cast<std::size_t>(i)] += (i % 2 ? 0.1 : -0.1);
  const double base = eval::robustScale(v, 0.0);
  QVERIFY(std::abs(base - 1.4826 * 0.1) < 1e-9);
  // Ten wild values barely move it (a standard deviation would grow 300-fold).
  for (int i = 0; i < 10; ++i) v.push_back(100.0);
  QVERIFY(eval::robustScale(v, 0.0) < 3 * base);
  QCOMPARE(eval::robustScale({}, 0.5), 0.5);
}

QTEST_GUILESS_MAIN(TestEvalMetrics)
#include "test_eval_metrics.moc"
