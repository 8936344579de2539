// `hocap fix`: the window's fixes from a script. A held pose lands in constraints.json as the
// window writes it, a nudge starts from the pose shown (the held one), a joint is held, release
// takes only what it names, a swap range is kept, every fix is one undo step of the studio
// session (the window's Edit > Undo), bad requests exit 2 naming what is wrong, and --run
// re-optimises around the frame: the held pose is object-track's and joint's result there.
#include <QtTest>
#include <nlohmann/json.hpp>

#include "io/annotation_files.h"
#include "io/npy.h"
#include "io/sequence.h"
#include "pipeline/constraints.h"
#include "review/studio_session.h"
#include "test_support.h"

using namespace hocap;
using test::qs;
namespace fs = std::filesystem;

class TestFixCommand : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void fixesAreHeldAndUndoable();
  void badFixesExitTwo();
  void runReoptimisesAroundTheFrame();

 private:
  test::ProcessResult fix(QStringList args) const {
    args.prepend(qs(seq_));
    args.prepend("fix");
    return test::runCli(args);
  }
  pipeline::Constraints constraints() const { return pipeline::readConstraints(seq_ / pipeline::kConstraintsFile); }

  std::unique_ptr<test::TempDir> dir_;
  fs::path seq_;
  std::string object_;
  int N_ = 0;
};

void TestFixCommand::initTestCase() {
  dir_ = std::make_unique<test::TempDir>("fix-command");
  seq_ = test::sequenceIn(test::copyTree(fs::path(HOCAP_TEST_DATA) / "synth_a", dir_->path() / "root"));
  const auto r = test::runCli({"run", qs(seq_), "--stages", "segment,hand-detect,hand-triangulate,object-init,object-track,hand-fit", "--frames", "0:14"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
  const auto s = *io::loadSequence(seq_).sequence;
  object_ = s.objects[0].id;
  N_ = s.numFrames();
}

void TestFixCommand::fixesAreHeldAndUndoable() {
  auto r = fix({"--frame", "5", "--hold-object", QString::fromStdString(object_), "--pose", "0,0,0,1,0.1,0.2,0.3"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
  auto c = constraints();
  QVERIFY(c.heldPose(object_, 5)->translation().isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
  // A nudge from the held pose: 1 mm along x and 90 degrees about z.
  r = fix({"--frame", "5", "--nudge-object", QString::fromStdString(object_), "--by", "0.001,0,0,90"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
  c = constraints();
  QCOMPARE(c.objects[object_].size(), std::size_t{1});  // replaced, not added
  const auto held = *c.heldPose(object_, 5);
  QVERIFY(held.translation().isApprox(Eigen::Vector3d(0.101, 0.2, 0.3), 1e-9));
  QVERIFY(std::abs(Eigen::AngleAxisd(held.linear()).angle() - M_PI / 2) < 1e-9);
  r = fix({"--frame", "5", "--hold-joint", "right:8", "--world", "0.1,0.1,0.5"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
  // Dragging the held joint in a camera keeps its depth there.
  const auto s = *io::loadSequence(seq_).sequence;
  const auto& cam = s.realsense[0];
  r = fix({"--frame", "5", "--drag-joint", "right:8", "--view", QString::fromStdString(cam.serial), "--to", "300,200"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
  c = constraints();
  const auto joints = c.heldJoints("right", 5);
  QCOMPARE(joints.size(), std::size_t{1});
  const Eigen::Vector3d before = cam.world_from_cam->inverse() * Eigen::Vector3d(0.1, 0.1, 0.5);
  const Eigen::Vector3d after = cam.world_from_cam->inverse() * joints[0].world;
  QVERIFY2(std::abs(before.z() - after.z()) < 1e-9, "the depth in the dragged camera is kept");
  r = fix({"--swap-hands", "2:4", "--list"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
  const auto listed = nlohmann::json::parse(r.out.toStdString());
  QCOMPARE(listed["swap_hands"].size(), std::size_t{1});
  QVERIFY(listed["hands"].contains("right") && listed["objects"].contains(object_));
  r = fix({"--frame", "5", "--release", "right"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
  c = constraints();
  QVERIFY(c.heldJoints("right", 5).empty());
  QVERIFY(c.heldPose(object_, 5));  // the object's fix stays
  // Each was one undo step, as in the window.
  const auto s2 = *io::loadSequence(seq_).sequence;
  review::StudioSession session(s2, seq_);
  QVERIFY2(QString::fromStdString(session.undoText()).contains("release"), session.undoText().c_str());
  session.undo();
  QCOMPARE(constraints().heldJoints("right", 5).size(), std::size_t{1});
  session.undo();
  QVERIFY(constraints().swap_hands.empty());
}

void TestFixCommand::badFixesExitTwo() {
  const auto check = [&](const QStringList& args, const char* says) {
    const auto r = fix(args);
    QVERIFY2(r.exitCode == 2 && r.err.contains(says), qPrintable(args.join(' ') + " -> " + QString::number(r.exitCode) + ": " + r.err));
  };
  check({"--frame", "5", "--hold-object", "no_such", "--pose", "0,0,0,1,0,0,0"}, "no object 'no_such'");
  check({"--frame", "5000", "--hold-object", QString::fromStdString(object_), "--pose", "0,0,0,1,0,0,0"}, "--frame 5000");
  check({"--frame", "5", "--hold-object", QString::fromStdString(object_), "--pose", "0,0,0,2,0,0,0"}, "unit length");
  check({"--frame", "5", "--hold-object", QString::fromStdString(object_), "--pose", "0,0,x,1,0,0,0"}, "'x' is not a number");
  check({"--frame", "5", "--hold-joint", "middle:3", "--world", "0,0,0"}, "right:J or left:J");
  check({"--frame", "5", "--hold-joint", "right:3", "--world", "0,0,0", "--release", "right"}, "one fix per call");
  check({"--frame", "7", "--run"}, "no fix holds anything at frame 7");
}

void TestFixCommand::runReoptimisesAroundTheFrame() {
  const auto tracked = io::readNpy(seq_ / "processed/object_pose_solver/poses_o.npy").values<float>();
  Eigen::Isometry3d held = io::poseFromXyzwT(tracked.data() + 9 * 7);  // object 0, frame 9
  held.translation() += Eigen::Vector3d(0.004, 0, 0);
  const Eigen::Quaterniond q(held.linear());
  const QString pose = QString("%1,%2,%3,%4,%5,%6,%7").arg(q.x(), 0, 'g', 17).arg(q.y(), 0, 'g', 17).arg(q.z(), 0, 'g', 17).arg(q.w(), 0, 'g', 17)
                           .arg(held.translation().x(), 0, 'g', 17).arg(held.translation().y(), 0, 'g', 17).arg(held.translation().z(), 0, 'g', 17);
  const auto r = fix({"--frame", "9", "--hold-object", QString::fromStdString(object_), "--pose", pose, "--run", "--radius", "3"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
  QVERIFY2(r.out.contains("re-optimised 6:13 (object-track,joint)"), qPrintable(r.out));
  std::array<float, 7> want{};
  io::poseToXyzwT(*constraints().heldPose(object_, 9), want.data());
  for (const char* file : {"processed/object_pose_solver/poses_o.npy", "processed/joint_pose_solver/poses_o.npy"}) {
    const auto got = io::readNpy(seq_ / file).values<float>();
    for (int i = 0; i < 7; ++i) QCOMPARE(got[static_cast<std::size_t>(9 * 7 + i)], want[static_cast<std::size_t>(i)]);
  }
  // The re-run is one undo step too.
  const auto s = *io::loadSequence(seq_).sequence;
  review::StudioSession session(s, seq_);
  QVERIFY2(QString::fromStdString(session.undoText()).contains("re-optimise around frame 9"), session.undoText().c_str());
}

QTEST_GUILESS_MAIN(TestFixCommand)
#include "test_fix_command.moc"
