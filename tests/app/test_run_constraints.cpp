// `hocap run` with an annotator's fixes (processed/studio/constraints.json) and with changed
// stage parameters (--param): a held object pose is the result on its frame, a held hand joint
// pulls the fit there, a swap range swaps the triangulated hands, overrides show in run.json
// and change the results, and frames outside --frames never change. Short ranges: the suite
// runs in seconds.
#include <QtTest>
#include <nlohmann/json.hpp>

#include "io/annotation_files.h"
#include "io/npy.h"
#include "io/sequence.h"
#include "pipeline/constraints.h"
#include "objects/sdf_tracker.h"
#include "test_support.h"

using namespace hocap;
using test::qs;

class TestRunConstraints : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void heldObjectPoseIsTheResult();
  void paramOverrideShowsAndChangesResults();
  void badParamOrConstraintsExitTwo();
  void heldHandJointPullsTheFit();
  void swapRangeSwapsTheHands();
  void jointStageHoldsTheFixes();
  void cleanup();

 private:
  std::vector<float> read(const std::string& rel) const { return io::readNpy(seq_ / rel).values<float>(); }
  test::ProcessResult run(QStringList args) const {
    args.prepend(qs(seq_));
    args.prepend("run");
    return test::runCli(args);
  }
  std::filesystem::path constraintsFile() const { return seq_ / pipeline::kConstraintsFile; }

  std::unique_ptr<test::TempDir> dir_;
  std::filesystem::path seq_;
  int N_ = 0, K_ = 0;
  std::vector<float> tracked_, rawJoints_;
};

namespace {

constexpr const char* kPoses = "processed/object_pose_solver/poses_o.npy";
constexpr const char* kRaw = "processed/hand_detection/mp_joints_3d_raw.npy";
constexpr const char* kSmoothed = "processed/hand_detection/mp_joints_3d_interpolated.npy";
constexpr const char* kFitted = "processed/hand_pose_solver/joints_3d.npy";

// Whether frames outside [a, b) of (rows, N, per) arrays are bit for bit the same.
bool sameOutside(const std::vector<float>& x, const std::vector<float>& y, int rows, int N, int per, int a, int b) {
  if (x.size() != y.size()) return false;
  for (int r = 0; r < rows; ++r)
    for (int f = 0; f < N; ++f) {
      if (f >= a && f < b) continue;
      const auto at = (static_cast<std::size_t>(r) * N + f) * per;
      if (!std::equal(x.begin() + at, x.begin() + at + per, y.begin() + at)) return false;
    }
  return true;
}

}  // namespace

void TestRunConstraints::initTestCase() {
  dir_ = std::make_unique<test::TempDir>("run-constraints");
  const auto root = test::copyTree(std::filesystem::path(HOCAP_TEST_DATA) / "synth_a", dir_->path() / "root");
  seq_ = test::sequenceIn(root);
  const auto r = run({"--stages", "segment,hand-detect,hand-triangulate,object-init,object-track"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
  const auto s = *io::loadSequence(seq_).sequence;
  N_ = s.numFrames();
  K_ = static_cast<int>(s.objects.size());
  tracked_ = read(kPoses);
  rawJoints_ = read(kRaw);
}

void TestRunConstraints::cleanup() { std::filesystem::remove(constraintsFile()); }

void TestRunConstraints::heldObjectPoseIsTheResult() {
  const auto s = *io::loadSequence(seq_).sequence;
  // The held pose: the tracked one moved 5 mm and turned 2 degrees, which no solve would give.
  Eigen::Isometry3d held = io::poseFromXyzwT(tracked_.data() + (0 * N_ + 12) * 7);
  held.translation() += Eigen::Vector3d(0.005, 0, 0);
  held.linear() = held.linear() * Eigen::AngleAxisd(2 * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pipeline::Constraints c;
  c.objects[s.objects[0].id].push_back({12, held});
  pipeline::writeConstraints(constraintsFile(), c);
  const auto r = run({"--stages", "object-track", "--frames", "10:16"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
  const auto poses = read(kPoses);
  // As the stage stores it: through the file's text and float32.
  std::array<float, 7> want{};
  io::poseToXyzwT(pipeline::readConstraints(constraintsFile()).objects.at(s.objects[0].id)[0].world_from_object, want.data());
  for (int i = 0; i < 7; ++i) QCOMPARE(poses[(0 * N_ + 12) * 7 + i], want[static_cast<std::size_t>(i)]);  // exactly, as stored
  QVERIFY(sameOutside(poses, tracked_, K_, N_, 7, 10, 16));
  const auto q = nlohmann::json::parse(test::readText(seq_ / "processed/object_pose_solver/quality.json"));
  QCOMPARE(q["tracks"][s.objects[0].id]["held"][12].get<double>(), 1.0);
  const auto runJson = nlohmann::json::parse(test::readText(seq_ / "processed/object_pose_solver/run.json"));
  bool listed = false;
  for (const auto& in : runJson["inputs"]) listed |= in["path"].get<std::string>() == constraintsFile().string();
  QVERIFY2(listed, runJson["inputs"].dump().c_str());
}

void TestRunConstraints::paramOverrideShowsAndChangesResults() {
  const auto r = run({"--stages", "object-track", "--frames", "10:16", "--param", "object-track.smoothness=2", "--param",
                      "object-track.huber_m=0", "--json"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
  QCOMPARE(nlohmann::json::parse(r.out.toStdString())["parameters"]["object-track"]["smoothness"].get<double>(), 2.0);
  const auto runJson = nlohmann::json::parse(test::readText(seq_ / "processed/object_pose_solver/run.json"));
  QCOMPARE(runJson["parameters"]["smoothness"].get<double>(), 2.0);
  QCOMPARE(runJson["parameters"]["huber_m"].get<double>(), 0.0);
  const auto poses = read(kPoses);
  QVERIFY(sameOutside(poses, tracked_, K_, N_, 7, 10, 16));
  // Without overrides the same range gives the reference results again (up to the float32
  // start a range run reads where the full run carried doubles).
  const auto again = run({"--stages", "object-track", "--frames", "10:16"});
  QVERIFY2(again.exitCode == 0, qPrintable(again.out + again.err));
  const auto plain = read(kPoses);
  double changed = 0, reference = 0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    changed = std::max(changed, double(std::abs(poses[i] - tracked_[i])));
    reference = std::max(reference, double(std::abs(plain[i] - tracked_[i])));
  }
  qInfo("largest change of a pose value: %.2e with smoothness 2 and no Huber, %.2e with the defaults", changed, reference);
  QVERIFY(changed > 1e-4);
  QVERIFY(reference < 1e-5);
  QCOMPARE(nlohmann::json::parse(test::readText(seq_ / "processed/object_pose_solver/run.json"))["parameters"]["smoothness"].get<double>(),
           objects::TrackerParams{}.smoothness);
}

void TestRunConstraints::badParamOrConstraintsExitTwo() {
  const auto before = read(kPoses);  // what the earlier tests left
  for (const char* bad : {"object-track.smoothnes=1", "object-track.smoothness=-3", "teleport.speed=1", "object-track.smoothness"}) {
    const auto r = run({"--stages", "object-track", "--frames", "10:12", "--param", bad});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains(bad), qPrintable(r.err));
  }
  test::writeText(constraintsFile(), R"({"swap_hands": [[9, 3]]})");
  const auto r = run({"--stages", "object-track", "--frames", "10:12"});
  QCOMPARE(r.exitCode, 2);
  QVERIFY2(r.err.contains(qs(constraintsFile())), qPrintable(r.err));
  QVERIFY(read(kPoses) == before);  // nothing ran
}

void TestRunConstraints::heldHandJointPullsTheFit() {
  const auto base = run({"--stages", "hand-fit", "--frames", "10:13"});
  QVERIFY2(base.exitCode == 0, qPrintable(base.out + base.err));
  const auto before = read(kFitted);
  const int f = 11, j = 8;  // the right index fingertip
  const auto at = [&](const std::vector<float>& v) {
    const auto i = ((0 * static_cast<std::size_t>(N_) + f) * 21 + j) * 3;
    return Eigen::Vector3d(v[i], v[i + 1], v[i + 2]);
  };
  const Eigen::Vector3d target = at(before) + Eigen::Vector3d(0, 0.015, 0);
  pipeline::Constraints c;
  c.hands["right"].push_back({f, j, target});
  pipeline::writeConstraints(constraintsFile(), c);
  const auto r = run({"--stages", "hand-fit", "--frames", "10:13"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
  const auto after = read(kFitted);
  const double was = (at(before) - target).norm(), now = (at(after) - target).norm();
  qInfo("held fingertip: %.1f mm from its target before, %.1f mm after", was * 1000, now * 1000);
  QVERIFY2(now < 0.6 * was, qPrintable(QString::number(now * 1000)));
  QVERIFY(sameOutside(after, before, 2, N_, 21 * 3, 10, 13));
}

// The joint refinement runs after the fixes too: a held object pose stays the result on its
// frame (the hands fit around it), and a held joint stays where hand-fit put it rather than
// drifting back towards the depth points; with held_joint_weight 0 it drifts.
void TestRunConstraints::jointStageHoldsTheFixes() {
  const auto s = *io::loadSequence(seq_).sequence;
  const auto base = run({"--stages", "hand-fit", "--frames", "10:16"});
  QVERIFY2(base.exitCode == 0, qPrintable(base.out + base.err));
  const int f = 11, j = 8;
  const auto at = [&](const std::vector<float>& v) {
    const auto i = ((0 * static_cast<std::size_t>(N_) + f) * 21 + j) * 3;
    return Eigen::Vector3d(v[i], v[i + 1], v[i + 2]);
  };
  const Eigen::Vector3d target = at(read(kFitted)) + Eigen::Vector3d(0, 0.015, 0);
  Eigen::Isometry3d held = io::poseFromXyzwT(tracked_.data() + (0 * N_ + 12) * 7);
  held.translation() += Eigen::Vector3d(0.004, 0, 0);
  pipeline::Constraints c;
  c.hands["right"].push_back({f, j, target});
  c.objects[s.objects[0].id].push_back({12, held});
  pipeline::writeConstraints(constraintsFile(), c);
  const auto fixed = run({"--stages", "object-track,hand-fit,joint", "--frames", "10:16"});
  QVERIFY2(fixed.exitCode == 0, qPrintable(fixed.out + fixed.err));
  const double fitted = (at(read(kFitted)) - target).norm();
  const auto jointJoints = read("processed/joint_pose_solver/joints_3d.npy");
  const double joined = (at(jointJoints) - target).norm();
  const auto poses = read("processed/joint_pose_solver/poses_o.npy");
  std::array<float, 7> want{};
  io::poseToXyzwT(pipeline::readConstraints(constraintsFile()).objects.at(s.objects[0].id)[0].world_from_object, want.data());
  for (int i = 0; i < 7; ++i) QCOMPARE(poses[(0 * N_ + 12) * 7 + i], want[static_cast<std::size_t>(i)]);
  const auto q = nlohmann::json::parse(test::readText(seq_ / "processed/joint_pose_solver/quality.json"));
  QCOMPARE(q["tracks"][s.objects[0].id]["held"][12].get<double>(), 1.0);
  QCOMPARE(q["tracks"]["right"]["held"][f].get<double>(), 1.0);

  const auto free = run({"--stages", "joint", "--frames", "10:16", "--param", "joint.held_joint_weight=0"});
  QVERIFY2(free.exitCode == 0, qPrintable(free.out + free.err));
  const double drifted = (at(read("processed/joint_pose_solver/joints_3d.npy")) - target).norm();
  qInfo("held fingertip after hand-fit %.2f mm from its target, after joint %.2f mm (%.2f mm without the held term)", fitted * 1000,
        joined * 1000, drifted * 1000);
  QVERIFY2(joined <= fitted + 0.0005, qPrintable(QString::number(joined * 1000)));
  QVERIFY2(joined < drifted, qPrintable(QString("%1 vs %2 mm").arg(joined * 1000).arg(drifted * 1000)));
}

void TestRunConstraints::swapRangeSwapsTheHands() {
  pipeline::Constraints c;
  c.swap_hands.push_back({5, 8});
  pipeline::writeConstraints(constraintsFile(), c);
  const auto r = run({"--stages", "hand-triangulate"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
  const auto raw = read(kRaw);
  const std::size_t hand = 21 * 3, side = static_cast<std::size_t>(N_) * hand;
  for (int f = 0; f < N_; ++f) {
    const auto at = static_cast<std::size_t>(f) * hand;
    const bool swapped = f >= 5 && f < 8;
    QVERIFY(std::equal(raw.begin() + at, raw.begin() + at + hand, rawJoints_.begin() + at + (swapped ? side : 0)));
    QVERIFY(std::equal(raw.begin() + side + at, raw.begin() + side + at + hand, rawJoints_.begin() + at + (swapped ? 0 : side)));
  }
  // The fix taken away, the joints are the reference ones again.
  std::filesystem::remove(constraintsFile());
  QCOMPARE(run({"--stages", "hand-triangulate"}).exitCode, 0);
  QVERIFY(read(kRaw) == rawJoints_);
  const auto smoothed = read(kSmoothed);
  // As a GUI fix re-runs it: on a range around the swap, the frames outside keep their joints.
  pipeline::writeConstraints(constraintsFile(), c);
  const auto ranged = run({"--stages", "hand-triangulate", "--frames", "4:9"});
  QVERIFY2(ranged.exitCode == 0, qPrintable(ranged.out + ranged.err));
  const auto rawRanged = read(kRaw);
  QVERIFY(std::equal(rawRanged.begin() + 6 * hand, rawRanged.begin() + 7 * hand, rawJoints_.begin() + side + 6 * hand));
  QVERIFY(sameOutside(rawRanged, rawJoints_, 2, N_, 21 * 3, 4, 9));
  QVERIFY(sameOutside(read(kSmoothed), smoothed, 2, N_, 21 * 3, 4, 9));
}

QTEST_GUILESS_MAIN(TestRunConstraints)
#include "test_run_constraints.moc"
