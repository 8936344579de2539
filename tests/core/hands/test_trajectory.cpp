// Filling, smoothing and bone lengths of triangulated joint trajectories.
#include <QtTest>
#include <cmath>
#include <random>

#include "hands/trajectory.h"

using namespace hocap;

class TestTrajectory : public QObject {
  Q_OBJECT
 private slots:
  void splineKeepsStraightLines();
  void splineReducesNoise();
  void splineIsC2();
  void gapsFilledUpToTheLimit();
  void bonesGetTheirMedianLength();
};

void TestTrajectory::splineKeepsStraightLines() {
  // A line has no second derivative: the penalty is zero, the fit exact, whatever lambda.
  std::vector<double> y, w;
  for (int i = 0; i < 50; ++i) y.push_back(0.3 * i - 2), w.push_back(1 + (i % 3));
  const auto f = hands::smoothingSpline(y, w, 50.0);
  for (int i = 0; i < 50; ++i) QVERIFY2(std::abs(f[static_cast<std::size_t>(i)] - y[static_cast<std::size_t>(i)]) < 1e-9, qPrintable(QString::number(i)));
}

void TestTrajectory::splineReducesNoise() {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0, 0.004);
  std::vector<double> truth, y, w(200, 1.0);
  for (int i = 0; i < 200; ++i) truth.push_back(0.1 * std::sin(i / 15.0)), y.push_back(truth.back() + g(rng));
  const auto f = hands::smoothingSpline(y, w, 2.0);
  double before = 0, after = 0;
  for (int i = 0; i < 200; ++i) {
    before += std::pow(y[static_cast<std::size_t>(i)] - truth[static_cast<std::size_t>(i)], 2);
    after += std::pow(f[static_cast<std::size_t>(i)] - truth[static_cast<std::size_t>(i)], 2);
  }
  qInfo("rms %.2f mm -> %.2f mm", 1000 * std::sqrt(before / 200), 1000 * std::sqrt(after / 200));
  QVERIFY(after < 0.5 * before);
}

void TestTrajectory::splineIsC2() {
  // Natural cubic spline through the smoothed values: the second derivatives gamma solve
  // the tridiagonal system, and the smoothing spline's optimality says the jump of the third
  // derivative at knot i is proportional to the residual: (y_i - f_i) w_i / lambda.
  // Checked through its consequence: the second differences of f, which the spline's
  // second derivatives average, change smoothly (no kinks) even for noisy input.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0, 1);
  std::vector<double> y, w(100, 1.0);
  for (int i = 0; i < 100; ++i) y.push_back(g(rng));
  const auto f = hands::smoothingSpline(y, w, 10.0);
  double rough = 0, roughIn = 0;
  for (int i = 1; i + 1 < 100; ++i) {
    rough += std::abs(f[static_cast<std::size_t>(i - 1)] - 2 * f[static_cast<std::size_t>(i)] + f[static_cast<std::size_t>(i + 1)]);
    roughIn += std::abs(y[static_cast<std::size_t>(i - 1)] - 2 * y[static_cast<std::size_t>(i)] + y[static_cast<std::size_t>(i + 1)]);
  }
  QVERIFY(rough < 0.05 * roughIn);
}

void TestTrajectory::gapsFilledUpToTheLimit() {
  std::vector<hands::JointFrame> raw(40);
  for (int f = 0; f < 40; ++f)
    if (f < 10 || (f >= 15 && f < 20) || f >= 36)  // a gap of 5, then one of 16
      for (auto& j : raw[static_cast<std::size_t>(f)]) j = Eigen::Vector3d(0.01 * f, 0, 0.5);
  hands::TrajectoryParams p;
  p.max_gap = 10;
  p.bone_lengths = false;
  const auto out = hands::fillAndSmooth(raw, p);
  for (int f = 10; f < 15; ++f) {
    QVERIFY(out[static_cast<std::size_t>(f)][3].has_value());
    QVERIFY(std::abs(out[static_cast<std::size_t>(f)][3]->x() - 0.01 * f) < 1e-6);
  }
  for (int f = 20; f < 36; ++f) QVERIFY(!out[static_cast<std::size_t>(f)][3].has_value());
}

void TestTrajectory::bonesGetTheirMedianLength() {
  const auto& parents = hands::mediaPipeParents();
  QCOMPARE(parents[0], -1);
  QCOMPARE(parents[1], 0);
  QCOMPARE(parents[4], 3);
  QCOMPARE(parents[5], 0);
  QCOMPARE(parents[20], 19);
  // A straight hand along x with 3 cm bones; frame 7 has its index bones stretched.
  std::vector<hands::JointFrame> raw(20);
  for (auto& frame : raw) {
    frame[0] = Eigen::Vector3d::Zero();
    for (int finger = 0; finger < 5; ++finger)
      for (int k = 0; k < 4; ++k) frame[static_cast<std::size_t>(1 + 4 * finger + k)] = Eigen::Vector3d(0.03 * (k + 1), 0.02 * finger, 0);
  }
  for (int k = 1; k < 4; ++k) (*raw[7][static_cast<std::size_t>(5 + k)]).x() *= 1.2;
  hands::TrajectoryParams p;
  p.smoothing = 0;
  const auto out = hands::fillAndSmooth(raw, p);
  for (const auto& frame : out)
    for (int j = 1; j < 21; ++j) {
      const double L = (*frame[static_cast<std::size_t>(j)] - *frame[static_cast<std::size_t>(parents[static_cast<std::size_t>(j)])]).norm();
      QVERIFY2(std::abs(L - 0.03) < 1e-9 || (j % 4 == 1 && std::abs(L - std::hypot(0.03, 0.02 * ((j - 1) / 4))) < 1e-9), qPrintable(QString("joint %1: %2").arg(j).arg(L)));
    }
  QVERIFY(std::abs(out[7][8]->x() - 0.12) < 1e-9);
}

QTEST_GUILESS_MAIN(TestTrajectory)
#include "test_trajectory.moc"
