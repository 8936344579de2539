// JointRefiner on a scene made here: the stand-in hand resting on a box, given to the refiner
// sunk 5 mm into it. With the hand's points it returns to the truth; with none, the
// interpenetration term alone still lifts it out against the tie to its input; the object,
// held by its own points, barely moves; bad input is a reason, never a crash.
#include <QtTest>

#include "joint/joint_refiner.h"
#include "sdf/sdf_bake.h"
#include "synth/mesh_tools.h"
#include "synth/standin_hand.h"

using namespace hocap;
using hands::Pose51;

class TestJointRefiner : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void penetrationDepthOfPointsInsideTheBox();
  void sunkHandComesBackWithItsPoints();
  void penetrationTermAloneLiftsTheHand();
  void badInputGivesReason();
  void heldObjectStaysAndHeldJointPulls();

 private:
  std::vector<joint::ObjectInput> objects(bool withPoints) const;
  joint::HandInput hand(const Pose51& input, bool withPoints) const;

  hands::ManoModel model_;
  std::array<double, 10> betas_{};
  Pose51 truth_ = Pose51::Zero();
  io::TriangleMesh box_;
  sdf::SdfGrid grid_;
  Eigen::Isometry3d boxPose_ = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Vector3f> boxPoints_, handPoints_;
};

void TestJointRefiner::initTestCase() {
  model_ = synth::makeStandinHand(hands::HandSide::Right);
  const auto out = hands::forward(model_, truth_, betas_);
  // A 6 cm box under the middle of the hand, its top 0.5 mm below the lowest vertex there.
  box_ = synth::makeBox(Eigen::Vector3d(0.06, 0.06, 0.06));
  grid_ = sdf::bakeSdf(box_);
  QVERIFY(grid_.is_signed);
  const Eigen::Vector3d centre = out.vertices.colwise().mean().transpose();
  double lowest = 1e9;
  for (Eigen::Index v = 0; v < out.vertices.rows(); ++v)
    if (std::abs(out.vertices(v, 0) - centre.x()) < 0.03 && std::abs(out.vertices(v, 2) - centre.z()) < 0.03) lowest = std::min(lowest, out.vertices(v, 1));
  boxPose_.translation() = Eigen::Vector3d(centre.x(), lowest - 0.0305, centre.z());
  for (const auto& p : box_.vertices) boxPoints_.push_back((boxPose_ * p.cast<double>()).cast<float>());
  for (Eigen::Index v = 0; v < out.vertices.rows(); ++v) handPoints_.push_back(out.vertices.row(v).transpose().cast<float>());
}

std::vector<joint::ObjectInput> TestJointRefiner::objects(bool withPoints) const {
  return {{"box", &grid_, boxPose_, std::nullopt, withPoints ? boxPoints_ : std::vector<Eigen::Vector3f>{}, false}};
}

joint::HandInput TestJointRefiner::hand(const Pose51& input, bool withPoints) const {
  return {0, &model_, betas_, input, std::nullopt, withPoints ? handPoints_ : std::vector<Eigen::Vector3f>{}, {}};
}

void TestJointRefiner::penetrationDepthOfPointsInsideTheBox() {
  const std::vector<Eigen::Vector3d> points{boxPose_.translation() + Eigen::Vector3d(0, 0.02, 0), boxPose_.translation() + Eigen::Vector3d(0, 0.2, 0)};
  const double d = joint::penetrationDepth(points, {&grid_}, {boxPose_});
  QVERIFY2(std::abs(d - 0.01) < 0.001, qPrintable(QString::number(d)));  // 1 cm under the top face
  QCOMPARE(joint::penetrationDepth({points[1]}, {&grid_}, {boxPose_}), 0.0);
}

void TestJointRefiner::sunkHandComesBackWithItsPoints() {
  Pose51 sunk = truth_;
  sunk[49] -= 0.005;
  const auto r = joint::JointRefiner().refine(objects(true), {hand(sunk, true)});
  QVERIFY2(r.ok, r.reason.c_str());
  const double error = (r.hands[0].tail<3>() - truth_.tail<3>()).norm();
  qInfo("penetration %.2f -> %.2f mm; hand translation error %.2f mm; object moved %.3f mm", 1000 * r.penetration_before_m[0],
        1000 * r.penetration_after_m[0], 1000 * error, 1000 * (r.objects[0].translation() - boxPose_.translation()).norm());
  QVERIFY(r.penetration_before_m[0] > 0.003);
  QVERIFY(r.penetration_after_m[0] < 0.001);
  QVERIFY(error < 0.001);
  QVERIFY((r.objects[0].translation() - boxPose_.translation()).norm() < 0.0005);
}

void TestJointRefiner::penetrationTermAloneLiftsTheHand() {
  Pose51 sunk = truth_;
  sunk[49] -= 0.005;
  const auto r = joint::JointRefiner().refine(objects(true), {hand(sunk, false)});
  QVERIFY2(r.ok, r.reason.c_str());
  // The hand may lift, tilt or bend its fingers: whatever moves its vertices least.
  const auto a = hands::forward(model_, sunk, betas_), b = hands::forward(model_, r.hands[0], betas_);
  const double moved = (b.vertices - a.vertices).rowwise().norm().maxCoeff();
  qInfo("without hand points: penetration %.2f -> %.2f mm, no vertex moved more than %.2f mm", 1000 * r.penetration_before_m[0],
        1000 * r.penetration_after_m[0], 1000 * moved);
  QVERIFY(r.penetration_after_m[0] < 0.3 * r.penetration_before_m[0]);
  QVERIFY(moved < 0.015);
  // Without the term the tie keeps the hand where it was given.
  joint::JointParams off;
  off.penetration = 0;
  const auto still = joint::JointRefiner(off).refine(objects(true), {hand(sunk, false)});
  QVERIFY((still.hands[0] - sunk).norm() < 1e-4);
  QVERIFY(still.penetration_after_m[0] > 0.9 * r.penetration_before_m[0]);
}

// An annotator's fixes: a held box does not give way to a sunk hand (the hand alone comes out),
// and a fingertip held 6 mm from the input is pulled there against the hand's own points.
void TestJointRefiner::heldObjectStaysAndHeldJointPulls() {
  Pose51 sunk = truth_;
  sunk[49] -= 0.005;
  auto held = objects(true);
  held[0].held = true;
  // The box is given 2 mm from where its points put it. Free, it still stays near what it was
  // given: the joint stage takes its input as the points' minimum (object-track's) and only a
  // hand moves it, a little here (this hand has points of its own and comes out instead).
  held[0].world_from_object.translation().y() += 0.002;
  auto free = held;
  free[0].held = false;
  const auto r = joint::JointRefiner().refine(held, {hand(sunk, true)});
  QVERIFY2(r.ok, r.reason.c_str());
  QVERIFY(r.objects[0].isApprox(held[0].world_from_object, 1e-12));
  QVERIFY(r.penetration_after_m[0] < 0.001);
  const auto moved = joint::JointRefiner().refine(free, {hand(sunk, true)});
  const double shift = (moved.objects[0].translation() - held[0].world_from_object.translation()).norm();
  qInfo("free box moved %.3f mm", shift * 1000);
  QVERIFY(shift > 1e-6 && shift < 0.0005);

  const int tip = 8;
  const auto given = hands::forward(model_, truth_, betas_);
  const Eigen::Vector3d target = given.joints21.row(tip).transpose() + Eigen::Vector3d(0, 0.006, 0);
  auto pulled = hand(truth_, true);
  pulled.held_joints = {{tip, target}};
  const auto a = joint::JointRefiner().refine(objects(true), {pulled});
  QVERIFY2(a.ok, a.reason.c_str());
  const double before = (given.joints21.row(tip).transpose() - target).norm();
  const double after = (hands::forward(model_, a.hands[0], betas_).joints21.row(tip).transpose() - target).norm();
  qInfo("held fingertip: %.2f mm from its target given, %.2f mm after the joint solve", before * 1000, after * 1000);
  QVERIFY2(after < 0.3 * before, qPrintable(QString::number(after * 1000)));
}

void TestJointRefiner::badInputGivesReason() {
  auto noGrid = objects(true);
  noGrid[0].grid = nullptr;
  auto r = joint::JointRefiner().refine(noGrid, {});
  QVERIFY(!r.ok);
  QVERIFY(r.reason.find("box") != std::string::npos);
  Pose51 bad = truth_;
  bad[10] = std::nan("");
  r = joint::JointRefiner().refine(objects(true), {hand(bad, true)});
  QVERIFY(!r.ok);
  QVERIFY(r.reason.find("right") != std::string::npos);
  r = joint::JointRefiner().refine({}, {});  // nothing to refine: nothing to do, not a failure
  QVERIFY(r.ok);
}

QTEST_GUILESS_MAIN(TestJointRefiner)
#include "test_joint_refiner.moc"
