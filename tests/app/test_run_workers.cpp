// `hocap run --worker KIND=COMMAND`: a lab's own segmenter and pose estimator behind the
// external-worker protocol doing the `segment` and `object-init` stages. The worker here is
// tests/fixtures/oracle_worker.py, which answers from the synthetic ground truth (masks) and
// from a FoundationPose run's files (poses), and crashes or hangs on a chosen frame: those
// frames get a clear per-frame error, and every other frame is computed.
#include <QtTest>
#include <nlohmann/json.hpp>

#include <Eigen/Geometry>
#include <cmath>

#include "io/npy.h"
#include "io/npz.h"
#include "io/pose_text.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace hocap;
using test::qs;

namespace {
QString oracle(const QString& args) {
  return QString("%1 %2/oracle_worker.py %3").arg(HOCAP_TEST_PYTHON, HOCAP_FIXTURES, args);
}
nlohmann::json runJson(const fs::path& folder) { return nlohmann::json::parse(test::readText(folder / "run.json")); }
// The run.json failures of one frame.
std::vector<std::string> failuresAt(const nlohmann::json& run, int frame) {
  std::vector<std::string> out;
  for (const auto& f : run["failures"])
    if (f["frame"].get<int>() == frame) out.push_back(f["reason"].get<std::string>());
  return out;
}
}  // namespace

class TestRunWorkers : public QObject {
  Q_OBJECT
 private slots:
  void segmenterWorkerWritesSam2Masks();
  void crashingAndHangingSegmenterCostOnlyTheirFrames();
  void poseWorkerEstimatesAreFusedAndKept();
  void handWorkerLandmarksAreWritten();
  void badWorkerOptionIsUsageError();
};

void TestRunWorkers::segmenterWorkerWritesSam2Masks() {
  test::TempDir dir("run-workers-seg");
  const fs::path seq = test::sequenceIn(test::copyTree(fs::path(HOCAP_TEST_DATA) / "synth_a", dir.path() / "root"));
  fs::remove_all(seq / "processed/segmentation/sam2");
  const auto r = test::runCli({"run", qs(seq), "--stages", "segment", "--frames", "0:8", "--threads", "2", "--worker", "segmenter=" + oracle("segmenter")});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
  const auto run = runJson(seq / "processed/segmentation");
  QCOMPARE(run["parameters"]["mode"].get<std::string>(), std::string("worker"));
  QCOMPARE(run["failures"].size(), std::size_t{0});
  // Prompts carried from the clicked view, then two points inside the last mask: the oracle
  // answers the true masks, so the propagation must keep asking about the right object.
  const auto e = test::runPython(QString::fromStdString(test::readText(fs::path(HOCAP_SOURCE_DIR) / "tests/acceptance/evaluate_segmentation.py")),
                                 {qs(seq), "--source", "sam2", "--frames", "0:8", "--bar", "0.99", "--min-mean", "0.85"});
  qInfo("%s", qPrintable(e.out.trimmed()));
  QVERIFY2(e.exitCode == 0, qPrintable(e.out + e.err));
  QVERIFY(fs::exists(seq / "processed/workers/segmenter.log"));
}

void TestRunWorkers::crashingAndHangingSegmenterCostOnlyTheirFrames() {
  test::TempDir dir("run-workers-fail");
  const fs::path seq = test::sequenceIn(test::copyTree(fs::path(HOCAP_TEST_DATA) / "synth_a", dir.path() / "root"));
  fs::remove_all(seq / "processed/segmentation/sam2");
  QElapsedTimer t;
  t.start();
  // Seven frames: the fixture moves ten times faster than a recording, so a two-frame gap is
  // as much as a per-image worker's propagation can bridge here.
  const auto r = test::runCli({"run", qs(seq), "--stages", "segment", "--frames", "0:7", "--threads", "2", "--worker-timeout", "1",
                               "--worker", "segmenter=" + oracle("segmenter --crash-at 2 --hang-at 4 --garbage-at 6")});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
  qInfo("7 frames with a crash, a hang and garbage: %.1f s", static_cast<double>(t.elapsed()) / 1000);
  const auto run = runJson(seq / "processed/segmentation");
  const auto check = [&](int frame, const std::string& what) {
    const auto reasons = failuresAt(run, frame);
    QVERIFY2(reasons.size() >= 8, qPrintable(QString("frame %1: %2 failures").arg(frame).arg(reasons.size())));  // every view
    for (const auto& reason : reasons) QVERIFY2(reason.find(what) != std::string::npos, reason.c_str());
  };
  check(2, "worker crashed (exit 1)");
  check(4, "no answer within 1 s");
  check(6, "answer is not JSON");
  for (int f : {0, 1, 3, 5}) QVERIFY2(failuresAt(run, f).empty(), qPrintable(QString::number(f)));
  // A failed view-frame is not written (no half mask looks complete); the others are.
  for (const auto& e : fs::directory_iterator(seq / "processed/segmentation/sam2")) {
    for (int f : {0, 1, 3, 5}) QVERIFY2(fs::exists(e.path() / "mask" / ("mask_00000" + std::to_string(f) + ".png")), e.path().c_str());
    for (int f : {2, 4, 6}) QVERIFY(!fs::exists(e.path() / "mask" / ("mask_00000" + std::to_string(f) + ".png")));
  }
  // The worker's stderr is kept for the lab.
  QVERIFY(test::readText(seq / "processed/workers/segmenter.log").find("CUDA error: out of memory") != std::string::npos);
}

void TestRunWorkers::poseWorkerEstimatesAreFusedAndKept() {
  test::TempDir dir("run-workers-pose");
  const fs::path root = dir.path() / "root";
  const fs::path seq = test::sequenceIn(test::copyTree(fs::path(HOCAP_TEST_DATA) / "synth_a", root));
  // The reference: FoundationPose's files imported.
  auto r = test::runCli({"run", qs(seq), "--stages", "object-init", "--frames", "0:6"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
  const auto solver = seq / "processed/fd_pose_solver";
  const auto imported = io::readNpy(solver / "fd_poses_merged_raw.npy").values<float>();
  // The same estimates, now answered by a worker (replaying them), which crashes on frame 2 in
  // one camera.
  const fs::path replay = dir.path() / "replay";
  for (const auto& e : fs::directory_iterator(solver))
    if (fs::is_directory(e.path() / "ob_in_cam")) {
      fs::create_directories(replay / e.path().filename());
      fs::rename(e.path() / "ob_in_cam", replay / e.path().filename() / "ob_in_cam");
    }
  fs::remove(solver / "fd_poses_merged_raw.npy");
  r = test::runCli({"run", qs(seq), "--stages", "object-init", "--frames", "0:6", "--worker",
                    "pose_estimator=" + oracle("pose_estimator --crash-at 2 --crash-serial 037522251142 --replay " + qs(replay))});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
  const auto run = runJson(solver);
  int crashes = 0;
  for (const auto& f : run["failures"]) {
    const auto reason = f["reason"].get<std::string>();
    if (reason.find("worker crashed (exit 1): CUDA error: out of memory") == std::string::npos) continue;
    QCOMPARE(f["frame"].get<int>(), 2);
    QVERIFY2(reason.starts_with("037522251142: "), reason.c_str());
    ++crashes;
  }
  QCOMPARE(crashes, 2);  // one per object
  // Fused from the same estimates: the same poses, except where the worker was not asked (a
  // view whose mask does not show the object) or crashed.
  const auto answered = io::readNpy(solver / "fd_poses_merged_raw.npy").values<float>();
  QCOMPARE(answered.size(), imported.size());
  const std::size_t N = 30;
  for (std::size_t k = 0; k < 2; ++k)
    for (std::size_t f = 0; f < 6; ++f) {
      const float* a = &answered[(k * N + f) * 7];
      const float* b = &imported[(k * N + f) * 7];
      const Eigen::Quaternionf qa(a[3], a[0], a[1], a[2]), qb(b[3], b[0], b[1], b[2]);
      const double deg = qa.angularDistance(qb) * 180 / M_PI;
      const double mm = (Eigen::Vector3f(a[4], a[5], a[6]) - Eigen::Vector3f(b[4], b[5], b[6])).norm() * 1000;
      QVERIFY2(deg < 1.0 && mm < 3.0, qPrintable(QString("object %1 frame %2: %3 deg, %4 mm").arg(k).arg(f).arg(deg).arg(mm)));
    }
  // The answers are kept where FoundationPose's would be, for later runs to import.
  QVERIFY(fs::exists(solver / "S01_1/ob_in_cam/037522251142/000004.txt"));
  QVERIFY(!io::readPoseText(solver / "S01_1/ob_in_cam/037522251142/000002.txt").pose);  // the crash: all -1
  QVERIFY(fs::exists(solver / "S01_1/ob_in_cam/043422252387/000002.txt"));
}

void TestRunWorkers::handWorkerLandmarksAreWritten() {
  test::TempDir dir("run-workers-hands");
  const fs::path seq = test::sequenceIn(test::copyTree(fs::path(HOCAP_TEST_DATA) / "synth_a", dir.path() / "root"));
  const fs::path file = seq / "processed/hand_detection/mp_handmarks_results.npz";
  const fs::path replay = dir.path() / "replay.npz";
  fs::copy_file(file, replay);
  const auto r = test::runCli({"run", qs(seq), "--stages", "hand-detect", "--redetect", "--frames", "0:4", "--threads", "2", "--worker",
                               "hand_landmarker=" + oracle("hand_landmarker --crash-at 2 --crash-serial 037522251142 --replay " + qs(replay))});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
  const auto run = runJson(seq / "processed/hand_detection");
  QCOMPARE(run["failures"].size(), std::size_t{1});
  QCOMPARE(run["failures"][0]["frame"].get<int>(), 2);
  QVERIFY2(run["failures"][0]["reason"].get<std::string>().starts_with("037522251142: worker crashed (exit 1)"), run.dump().c_str());
  // The worker's landmarks in HO-Cap's layout, the replayed ones; where it crashed, the earlier
  // file's values stay (here the same ones), and that file went to backup first.
  const auto before = io::readNpz(replay), after = io::readNpz(file);
  int compared = 0;
  for (const auto& key : before.keys()) {
    const auto a = after.at(key).values<std::int64_t>(), b = before.at(key).values<std::int64_t>();
    QCOMPARE(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      QCOMPARE(a[i], b[i]);
      compared += b[i] >= 0;
    }
  }
  QVERIFY(fs::exists(seq / "processed/backup"));
  QVERIFY(compared > 500);
}

void TestRunWorkers::badWorkerOptionIsUsageError() {
  const fs::path seq = test::sequenceIn(fs::path(HOCAP_TEST_DATA) / "synth_a");
  auto r = test::runCli({"run", qs(seq), "--stages", "segment", "--worker", "sam=/bin/true"});
  QCOMPARE(r.exitCode, 2);
  QVERIFY2(r.err.contains("KIND=COMMAND"), qPrintable(r.err));
  r = test::runCli({"run", qs(seq), "--stages", "segment", "--worker", "segmenter=/no/such/worker"});
  QCOMPARE(r.exitCode, 2);
  QVERIFY2(r.err.contains("/no/such/worker"), qPrintable(r.err));
}

QTEST_GUILESS_MAIN(TestRunWorkers)
#include "test_run_workers.moc"
