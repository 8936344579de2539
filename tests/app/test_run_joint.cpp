// `hocap run --stages ...,joint` on the 30-frame synthetic fixture: the joint results are no
// worse than object-track's and hand-fit's against ground truth and interpenetrate less
// (tests/acceptance/evaluate_joint.py, the script that also gives the 300-frame figures); a
// range run changes only its frames; without inputs the stage says which files it needs; the
// run ends with its time table.
#include <QtTest>

#include "io/npy.h"
#include "test_support.h"

using namespace hocap;
using test::qs;
namespace fs = std::filesystem;

class TestRunJoint : public QObject {
  Q_OBJECT
 private slots:
  void jointNoWorseAndPenetratesLess();
  void missingInputsNamed();
};

namespace {
test::ProcessResult runScript(const fs::path& script, const fs::path& seq) {
  return test::runPython("import runpy, sys; sys.argv = sys.argv[1:]; runpy.run_path(sys.argv[0], run_name='__main__')",
                         {qs(script), qs(seq)});
}
}  // namespace

void TestRunJoint::jointNoWorseAndPenetratesLess() {
  test::TempDir dir("run-joint");
  const auto root = test::copyTree(fs::path(HOCAP_TEST_DATA) / "synth_a", dir.path() / "root");
  const auto seq = test::sequenceIn(root);
  const auto r = test::runCli({"run", qs(seq), "--stages", "segment,hand-detect,hand-triangulate,object-init,object-track,hand-fit,joint"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
  // The time table closes a run of several stages.
  QVERIFY2(r.out.contains("stage") && r.out.contains("share") && r.out.contains("total"), qPrintable(r.out));
  const auto eval = runScript(fs::path(HOCAP_SOURCE_DIR) / "tests/acceptance/evaluate_joint.py", seq);
  qInfo("%s", qPrintable(eval.out));
  QVERIFY2(eval.exitCode == 0, qPrintable(eval.out + eval.err));
  const auto dirOut = seq / "processed/joint_pose_solver";
  QCOMPARE(io::readNpy(dirOut / "poses_o.npy").shape, (std::vector<std::size_t>{2, 30, 7}));
  QCOMPARE(io::readNpy(dirOut / "poses_m.npy").shape, (std::vector<std::size_t>{2, 30, 51}));
  QCOMPARE(io::readNpy(dirOut / "joints_3d.npy").shape, (std::vector<std::size_t>{2, 30, 21, 3}));

  // A range run: frames outside 10:20 keep their values exactly.
  const auto before = io::readNpy(dirOut / "poses_o.npy").values<float>();
  fs::copy_file(seq / "ground_truth/poses_o.npy", seq / "processed/object_pose_solver/poses_o.npy", fs::copy_options::overwrite_existing);
  const auto range = test::runCli({"run", qs(seq), "--stages", "joint", "--frames", "10:20"});
  QVERIFY2(range.exitCode == 0, qPrintable(range.err + range.out));
  const auto after = io::readNpy(dirOut / "poses_o.npy").values<float>();
  int changedInside = 0;
  for (int k = 0; k < 2; ++k)
    for (int f = 0; f < 30; ++f)
      for (int c = 0; c < 7; ++c) {
        const std::size_t i = (static_cast<std::size_t>(k) * 30 + f) * 7 + c;
        if (f < 10 || f >= 20) QCOMPARE(after[i], before[i]);
        else changedInside += after[i] != before[i];
      }
  QVERIFY(changedInside > 0);  // new inputs, new results inside the range
}

void TestRunJoint::missingInputsNamed() {
  test::TempDir dir("run-joint-missing");
  const auto root = test::copyTree(fs::path(HOCAP_TEST_DATA) / "synth_a", dir.path() / "root");
  const auto seq = test::sequenceIn(root);
  const auto r = test::runCli({"run", qs(seq), "--stages", "joint"});
  QVERIFY(r.exitCode != 0);
  QVERIFY2((r.out + r.err).contains("object_pose_solver/poses_o.npy") && (r.out + r.err).contains("hand-fit"), qPrintable(r.out + r.err));
  QVERIFY(!fs::exists(seq / "processed/joint_pose_solver/poses_o.npy"));
}

QTEST_GUILESS_MAIN(TestRunJoint)
#include "test_run_joint.moc"
