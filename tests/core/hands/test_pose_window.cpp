// The window pass's mean poses: a still or steadily moving hand is left where it is, noise
// shrinks, rotations average across the axis-angle's wrap at pi, and a gap splits the window.
#include <QtTest>

#include <Eigen/Geometry>
#include <random>

#include "hands/pose_window.h"

using hocap::hands::Pose51;

class TestPoseWindow : public QObject {
  Q_OBJECT
 private slots:
  void stillAndSteadyHandsStay();
  void noiseShrinks();
  void rotationAveragesAcrossPi();
  void gapSplitsTheWindow();
};

namespace {
Pose51 steady(int f) {
  Pose51 p = Pose51::Zero();
  p.head<3>() = Eigen::Vector3d(0.1, 0.2, 0.3) + 0.01 * f * Eigen::Vector3d(1, 0, 0);  // ~constant angular rate about x
  for (int k = 3; k < 48; ++k) p[k] = 0.1 * std::sin(k) + 0.002 * f;
  p.tail<3>() = Eigen::Vector3d(0.1, 0.0, 0.7) + 0.004 * f * Eigen::Vector3d(0, 1, 0);
  return p;
}
}  // namespace

void TestPoseWindow::stillAndSteadyHandsStay() {
  std::vector<std::optional<Pose51>> poses;
  for (int f = 0; f < 20; ++f) poses.push_back(steady(f));
  const auto mean = hocap::hands::windowMeanPoses(poses, {});
  for (int f = 3; f < 17; ++f) {
    QVERIFY(mean[f]);
    QVERIFY2((mean[f]->tail<48>() - poses[f]->tail<48>()).norm() < 1e-9, qPrintable(QString::number(f)));
    QVERIFY((mean[f]->head<3>() - poses[f]->head<3>()).norm() < 2e-4);  // a rotation's mean is not exactly linear
  }
  const auto off = hocap::hands::windowMeanPoses(poses, {0, 1.5});
  for (int f = 0; f < 20; ++f) QVERIFY((*off[f] - *poses[f]).norm() < 1e-12);
}

void TestPoseWindow::noiseShrinks() {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0, 0.01);
  std::vector<std::optional<Pose51>> poses;
  for (int f = 0; f < 60; ++f) {
    Pose51 p = steady(f);
    for (int k = 0; k < 51; ++k) p[k] += n(rng);
    poses.push_back(p);
  }
  const auto mean = hocap::hands::windowMeanPoses(poses, {});
  double before = 0, after = 0;
  for (int f = 0; f < 60; ++f) before += (*poses[f] - steady(f)).squaredNorm(), after += (*mean[f] - steady(f)).squaredNorm();
  qInfo("rms error %.4f before, %.4f after", std::sqrt(before / 60 / 51), std::sqrt(after / 60 / 51));
  QVERIFY(after < 0.5 * before);
}

void TestPoseWindow::rotationAveragesAcrossPi() {
  // About z through pi: the axis-angles jump from +z(pi-e) to -z(pi-e) while the rotation moves little.
  std::vector<std::optional<Pose51>> poses;
  for (int f = 0; f < 11; ++f) {
    const double a = M_PI - 0.1 + 0.02 * f;
    const Eigen::AngleAxisd aa(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix());
    Pose51 p = Pose51::Zero();
    p.head<3>() = aa.angle() * aa.axis();
    poses.push_back(p);
  }
  const auto mean = hocap::hands::windowMeanPoses(poses, {});
  for (int f = 3; f < 8; ++f) {  // whole windows
    const auto rot = [](const Pose51& p) { return Eigen::AngleAxisd(p.head<3>().norm(), p.head<3>().normalized()).toRotationMatrix(); };
    const double angle = Eigen::AngleAxisd(rot(*mean[f]).transpose() * rot(*poses[f])).angle();
    QVERIFY2(angle < 1e-3, qPrintable(QString::number(angle)));
    QVERIFY((mean[f]->head<3>() - poses[f]->head<3>()).norm() < 0.05);  // the branch of the frame's own axis-angle
  }
}

void TestPoseWindow::gapSplitsTheWindow() {
  std::vector<std::optional<Pose51>> poses(11);
  for (int f = 0; f < 5; ++f) poses[f] = Pose51::Zero();
  for (int f = 6; f < 11; ++f) poses[f] = Pose51::Constant(1.0);
  const auto mean = hocap::hands::windowMeanPoses(poses, {});
  QVERIFY(!mean[5]);
  QVERIFY(mean[4]->norm() < 1e-12);
  QVERIFY((*mean[6] - Pose51::Constant(1.0)).norm() < 1e-9);
}

QTEST_GUILESS_MAIN(TestPoseWindow)
#include "test_pose_window.moc"
