// The annotator's fixes as core operations: the pose shown is the last held one of the frame
// (as the stages take it), a nudge turns about the object's origin in world axes, holding twice
// replaces, release takes only what it names, a 2D drag keeps the joint's depth, the nearest
// joint is picked within the radius, and a fix decides which stages a re-optimisation runs.
#include <QtTest>

#include "pipeline/stage_names.h"
#include "review/fixes.h"

using namespace hocap;

class TestFixes : public QObject {
  Q_OBJECT
 private slots:
  void shownPoseIsTheLastHeld();
  void nudgeTurnsAboutTheObjectInWorldAxes();
  void holdReplacesReleaseTakesWhatItNames();
  void shownJointsTakeTheHeldOnes();
  void dragKeepsTheDepth();
  void nearestJointWithinTheRadius();
  void fixesDecideTheStages();
};

namespace {
Eigen::Isometry3d at(double x, double y, double z, double degZ = 0) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(degZ * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, z);
  return t;
}
geometry::PinholeCamera camera() {
  Eigen::Matrix3d K;
  K << 600, 0, 320, 0, 600, 240, 0, 0, 1;
  return {K, Eigen::Isometry3d::Identity(), 640, 480};  // at the origin, looking along +z
}
}  // namespace

void TestFixes::shownPoseIsTheLastHeld() {
  pipeline::Constraints c;
  const auto computed = at(1, 0, 0);
  QVERIFY(review::shownObjectPose(c, "A", 3, computed)->isApprox(computed));
  c.objects["A"].push_back({3, at(0, 1, 0)});
  c.objects["A"].push_back({3, at(0, 2, 0)});  // appended by a file's writer: the last wins
  QVERIFY(review::shownObjectPose(c, "A", 3, computed)->isApprox(at(0, 2, 0)));
  QVERIFY(review::shownObjectPose(c, "A", 4, computed)->isApprox(computed));
  QVERIFY(!review::shownObjectPose(c, "B", 3, std::nullopt));
}

void TestFixes::nudgeTurnsAboutTheObjectInWorldAxes() {
  const auto start = at(0.5, 0, 0, 30);
  const auto n = review::nudged(start, {0.001, 0, 0}, 10);
  QVERIFY(n.translation().isApprox(Eigen::Vector3d(0.501, 0, 0)));  // the origin moves only by the step
  const double deg = Eigen::AngleAxisd(n.linear()).angle() * 180 / M_PI;
  QVERIFY2(std::abs(deg - 40) < 1e-9, qPrintable(QString::number(deg)));
}

void TestFixes::holdReplacesReleaseTakesWhatItNames() {
  pipeline::Constraints c;
  review::holdObjectPose(c, "A", 5, at(1, 0, 0));
  review::holdObjectPose(c, "A", 5, at(2, 0, 0));
  review::holdObjectPose(c, "A", 6, at(3, 0, 0));
  QCOMPARE(c.objects["A"].size(), std::size_t{2});
  review::holdJoint(c, 0, 5, 8, {0, 0, 1});
  review::holdJoint(c, 0, 5, 8, {0, 0, 2});
  review::holdJoint(c, 1, 5, 4, {0, 1, 0});
  QCOMPARE(c.hands["right"].size(), std::size_t{1});
  QVERIFY(c.hands["right"].front().world.isApprox(Eigen::Vector3d(0, 0, 2)));
  QVERIFY_THROWS_EXCEPTION(std::invalid_argument, review::holdJoint(c, 0, 5, 21, {0, 0, 0}));
  review::releaseFixes(c, 5, "A", 0);  // the object and the right hand, not the left
  QCOMPARE(c.objects["A"].size(), std::size_t{1});
  QCOMPARE(c.objects["A"].front().frame, 6);
  QVERIFY(!c.hands.count("right"));
  QCOMPARE(c.hands["left"].size(), std::size_t{1});
  review::swapHands(c, {10, 20});
  QCOMPARE(c.swap_hands.size(), std::size_t{1});
  QVERIFY(c.swapped(15) && !c.swapped(20));
  QVERIFY_THROWS_EXCEPTION(std::invalid_argument, review::swapHands(c, {20, 20}));
}

void TestFixes::shownJointsTakeTheHeldOnes() {
  pipeline::Constraints c;
  review::HandJoints computed;
  computed[8] = Eigen::Vector3d(0, 0, 1);
  review::holdJoint(c, 1, 2, 8, {0, 0, 5});
  QVERIFY(review::shownHandJoints(c, 0, 2, computed)[8]->isApprox(Eigen::Vector3d(0, 0, 1)));  // the other hand's fix
  QVERIFY(review::shownHandJoints(c, 1, 2, computed)[8]->isApprox(Eigen::Vector3d(0, 0, 5)));
  QVERIFY(!review::shownHandJoints(c, 1, 2, computed)[0]);
}

void TestFixes::dragKeepsTheDepth() {
  const auto cam = camera();
  const Eigen::Vector3d joint(0.1, 0, 0.5);
  const auto moved = review::dragTarget(cam, joint, {320 + 300, 240});  // 300 px right at 0.5 m: 0.25 m
  QVERIFY(moved);
  QVERIFY2(moved->isApprox(Eigen::Vector3d(0.25, 0, 0.5), 1e-9), "depth kept, moved across the image");
  QVERIFY(!review::dragTarget(cam, Eigen::Vector3d(0, 0, -1), {320, 240}));
}

void TestFixes::nearestJointWithinTheRadius() {
  const auto cam = camera();
  review::HandJoints joints;
  joints[3] = Eigen::Vector3d(0, 0, 1);        // pixel (320, 240)
  joints[7] = Eigen::Vector3d(0.01, 0, 1);     // pixel (326, 240)
  QCOMPARE(review::nearestJoint(cam, joints, {325, 240}, 12), 7);
  QCOMPARE(review::nearestJoint(cam, joints, {318, 241}, 12), 3);
  QCOMPARE(review::nearestJoint(cam, joints, {400, 240}, 12), -1);
}

void TestFixes::fixesDecideTheStages() {
  pipeline::Constraints c;
  QVERIFY(review::stagesForFixesAt(c, 4).empty());
  review::holdObjectPose(c, "A", 4, at(0, 0, 0));
  QCOMPARE(review::stagesForFixesAt(c, 4), (std::vector<std::string>{pipeline::stage::kObjectTrack, pipeline::stage::kJoint}));
  review::holdJoint(c, 0, 4, 2, {0, 0, 1});
  QCOMPARE(review::stagesForFixesAt(c, 4),
           (std::vector<std::string>{pipeline::stage::kObjectTrack, pipeline::stage::kHandFit, pipeline::stage::kJoint}));
  QVERIFY(review::stagesForFixesAt(c, 5).empty());
  QCOMPARE(review::fixWindow(3, 10, 100).text(), std::string("0:14"));
  QCOMPARE(review::fixWindow(95, 10, 100).text(), std::string("85:100"));
}

QTEST_GUILESS_MAIN(TestFixes)
#include "test_fixes.moc"
