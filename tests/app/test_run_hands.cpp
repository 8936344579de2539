// `hocap run --stages hand-detect,hand-triangulate` on a synthetic recording: the imported
// MediaPipe landmarks triangulated per joint against the ground truth, and bad landmark
// files (NaN, a side missing, a frame with none) giving per-frame failures, never a crash.
#include <QtTest>

#include <fstream>
#include <nlohmann/json.hpp>

#include "geometry/pinhole_camera.h"
#include "hands/mano_files.h"
#include "hands/mano_surface.h"
#include "io/calibration.h"
#include "io/npy.h"
#include "io/sequence.h"
#include "test_support.h"

using namespace hocap;
using test::qs;

class TestRunHands : public QObject {
  Q_OBJECT
 private slots:
  void triangulatedJointsNearTruth();
  void badLandmarksArePerFrameFailures();
  void missingLandmarksStopTheStage();
  void handFitBelowPaperAndBetterThanKeypoints();
  void calibrationWritesTheSubjectsShape();
};

namespace {

// Median 3D error (mm) of `file` against ground truth over the joints present in both.
double medianErrorMm(const std::filesystem::path& seq, const std::string& file, double* coverage = nullptr) {
  const auto gt = io::readNpy(seq / "ground_truth/hand_joints_3d.npy").values<float>();
  const auto got = io::readNpy(seq / "processed/hand_detection" / file).values<float>();
  std::vector<double> e;
  int truth = 0;
  for (std::size_t i = 0; i + 2 < gt.size(); i += 3) {
    if (gt[i] == -1) continue;
    ++truth;
    if (got[i] == -1) continue;
    e.push_back(1000 * std::sqrt(std::pow(gt[i] - got[i], 2) + std::pow(gt[i + 1] - got[i + 1], 2) + std::pow(gt[i + 2] - got[i + 2], 2)));
  }
  if (coverage) *coverage = double(e.size()) / std::max(1, truth);
  if (e.empty()) return 1e9;
  std::nth_element(e.begin(), e.begin() + static_cast<std::ptrdiff_t>(e.size() / 2), e.end());
  return e[e.size() / 2];
}

}  // namespace

void TestRunHands::triangulatedJointsNearTruth() {
  test::TempDir dir("run-hands");
  const auto root = test::copyTree(std::filesystem::path(HOCAP_TEST_DATA) / "synth_a", dir.path() / "root");
  const auto seq = test::sequenceIn(root);
  const auto r = test::runCli({"run", qs(seq), "--stages", "hand-detect,hand-triangulate"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  double coverage = 0;
  const double raw = medianErrorMm(seq, "mp_joints_3d_raw.npy", &coverage);
  const double smooth = medianErrorMm(seq, "mp_joints_3d_interpolated.npy");
  qInfo("raw median %.2f mm (%.1f%% of joints), smoothed %.2f mm", raw, 100 * coverage, smooth);
  // 3 px detector noise in 8 views, 30 frames of fast motion (the 300-frame figures are in
  // the issue note): the raw joints sit at the noise floor of about 5 mm.
  QVERIFY2(raw < 6.0, qPrintable(QString::number(raw)));
  QVERIFY2(smooth < 8.0, qPrintable(QString::number(smooth)));
  QVERIFY(coverage > 0.95);
  QCOMPARE(io::readNpy(seq / "processed/hand_detection/mp_joints_3d_raw.npy").shape, (std::vector<std::size_t>{2, 30, 21, 3}));
  // Provenance of the two stages in their own folders, beside the shared outputs.
  const auto run = nlohmann::json::parse(test::readText(seq / "processed/hand_detection/triangulation/run.json"));
  QCOMPARE(run["stage"].get<std::string>(), std::string("hand-triangulate"));
  QVERIFY(std::filesystem::exists(seq / "processed/hand_detection/triangulation/quality.json"));
  QCOMPARE(nlohmann::json::parse(test::readText(seq / "processed/hand_detection/run.json"))["stage"].get<std::string>(), std::string("hand-detect"));
}

void TestRunHands::badLandmarksArePerFrameFailures() {
  test::TempDir dir("run-hands-bad");
  const auto root = test::copyTree(std::filesystem::path(HOCAP_TEST_DATA) / "synth_a", dir.path() / "root");
  const auto seq = test::sequenceIn(root);
  const auto npz = seq / "processed/hand_detection/mp_handmarks_results.npz";
  // As float: NaN in frame 3 for every view's right hand, the left hand gone from frame 10
  // on in every view, nothing at all in frame 20; one camera's key removed.
  const auto py = test::runPython(R"(
import numpy as np, sys
d = dict(np.load(sys.argv[1]))
keys = sorted(d)
out = {}
for k in keys[1:]:
    a = d[k].astype(np.float32)
    a[0, 3] = np.nan
    a[1, 10:] = -1
    a[:, 20] = -1
    out[k] = a
np.savez_compressed(sys.argv[1], **out)
)", {qs(npz)});
  QVERIFY2(py.exitCode == 0, qPrintable(py.err));
  const auto r = test::runCli({"run", qs(seq), "--stages", "hand-detect,hand-triangulate"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
  const auto run = nlohmann::json::parse(test::readText(seq / "processed/hand_detection/triangulation/run.json"));
  bool frame3 = false, left12 = false, frame20 = false, camera = false;
  for (const auto& f : run["failures"]) {
    const int frame = f["frame"].get<int>();
    const auto track = f["track"].get<std::string>();
    frame3 |= frame == 3 && track == "right";
    left12 |= frame == 12 && track == "left";
    frame20 |= frame == 20;
    camera |= frame == -1 && f["reason"].get<std::string>().find("no key") != std::string::npos;
  }
  QVERIFY(frame3 && left12 && frame20 && camera);
  // The other frames are triangulated.
  const auto raw = io::readNpy(seq / "processed/hand_detection/mp_joints_3d_raw.npy").values<float>();
  const auto at = [&](int side, int frame, int joint) { return raw[((static_cast<std::size_t>(side) * 30 + frame) * 21 + joint) * 3]; };
  QVERIFY(at(0, 3, 0) == -1 && at(0, 4, 0) != -1 && at(1, 5, 0) != -1 && at(1, 12, 0) == -1 && at(0, 20, 5) == -1);
}

void TestRunHands::missingLandmarksStopTheStage() {
  test::TempDir dir("run-hands-none");
  const auto root = test::copyTree(std::filesystem::path(HOCAP_TEST_DATA) / "synth_a", dir.path() / "root");
  const auto seq = test::sequenceIn(root);
  std::filesystem::remove(seq / "processed/hand_detection/mp_handmarks_results.npz");
  const auto r = test::runCli({"run", qs(seq), "--stages", "hand-triangulate"});
  QVERIFY(r.exitCode != 0);
  QVERIFY2((r.err + r.out).contains("mp_handmarks_results.npz: no hand landmarks"), qPrintable(r.err + r.out));
}

namespace {

struct FitErrors {
  double mpjpeMm = 0, reprojectionPx = 0;
};

// Fitted joints (2,N,21,3) against ground truth for one side: mean 3D error and mean 2D
// error of their projections into every RealSense view.
FitErrors fitErrors(const std::filesystem::path& seq, const std::string& file, int side) {
  const auto load = io::loadSequence(seq);
  const auto gt = io::readNpy(seq / "ground_truth/hand_joints_3d.npy").values<float>();
  const auto got = io::readNpy(seq / "processed/hand_pose_solver" / file).values<float>();
  const std::size_t N = gt.size() / (2 * 21 * 3);
  double e3 = 0, e2 = 0;
  int n3 = 0, n2 = 0;
  for (std::size_t f = 0; f < N; ++f)
    for (std::size_t j = 0; j < 21; ++j) {
      const std::size_t at = ((static_cast<std::size_t>(side) * N + f) * 21 + j) * 3;
      if (gt[at] == -1 || got[at] == -1) continue;
      const Eigen::Vector3d a(gt[at], gt[at + 1], gt[at + 2]), b(got[at], got[at + 1], got[at + 2]);
      e3 += (a - b).norm(), ++n3;
      for (const auto& c : load.sequence->realsense) {
        const geometry::PinholeCamera cam{c.K, *c.world_from_cam, c.width, c.height};
        const auto pa = cam.projectWorld(a), pb = cam.projectWorld(b);
        if (!pa || !pb || !cam.inFrustum(a)) continue;
        e2 += (pa->head<2>() - pb->head<2>()).norm(), ++n2;
      }
    }
  return {1000 * e3 / std::max(1, n3), e2 / std::max(1, n2)};
}

}  // namespace

void TestRunHands::handFitBelowPaperAndBetterThanKeypoints() {
  test::TempDir dir("run-hands-fit");
  const auto root = test::copyTree(std::filesystem::path(HOCAP_TEST_DATA) / "synth_a", dir.path() / "root");
  const auto seq = test::sequenceIn(root);
  const auto r = test::runCli({"run", qs(seq), "--stages", "segment,hand-detect,hand-triangulate,hand-fit"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
  const double paper[2] = {3.82, 4.58};  // the paper's right and left hand pixel errors
  for (int side = 0; side < 2; ++side) {
    const auto a = fitErrors(seq, "joints_3d_kpt.npy", side), b = fitErrors(seq, "joints_3d.npy", side);
    qInfo("side %d: keypoint pass %.2f mm %.2f px, surface pass %.2f mm %.2f px", side, a.mpjpeMm, a.reprojectionPx, b.mpjpeMm, b.reprojectionPx);
    QVERIFY(b.mpjpeMm < 8.0);
    QVERIFY(b.reprojectionPx < paper[side]);
    QVERIFY(b.reprojectionPx < a.reprojectionPx);
  }
  QCOMPARE(io::readNpy(seq / "processed/hand_pose_solver/poses_m.npy").shape, (std::vector<std::size_t>{2, 30, 51}));
  QCOMPARE(io::readNpy(seq / "processed/hand_pose_solver/poses_m_kpt.npy").shape, (std::vector<std::size_t>{2, 30, 51}));

  // The optional window pass: recorded in run.json, it moves the keypoint poses a little and
  // keeps them on the joints.
  const auto before = io::readNpy(seq / "processed/hand_pose_solver/poses_m_kpt.npy").values<float>();
  const auto w = test::runCli({"run", qs(seq), "--stages", "hand-fit", "--hand-window", "2"});
  QVERIFY2(w.exitCode == 0, qPrintable(w.err + w.out));
  std::ifstream runJson(seq / "processed/hand_pose_solver/run.json");
  QCOMPARE(nlohmann::json::parse(runJson)["parameters"]["window_radius"].get<int>(), 2);
  const auto after = io::readNpy(seq / "processed/hand_pose_solver/poses_m_kpt.npy").values<float>();
  double moved = 0;
  for (std::size_t i = 0; i < after.size(); ++i) moved = std::max(moved, double(std::abs(after[i] - before[i])));
  QVERIFY(moved > 1e-5);
  for (int side = 0; side < 2; ++side) QVERIFY(fitErrors(seq, "joints_3d_kpt.npy", side).mpjpeMm < 8.0);
  QVERIFY(test::runCli({"run", qs(seq), "--stages", "hand-fit", "--hand-window", "-1"}).exitCode != 0);

  // Without the MANO files the stage stops and names what it looked for.
  std::filesystem::remove_all(root / "mano_models");
  const auto none = test::runCli({"run", qs(seq), "--stages", "hand-fit"});
  QVERIFY(none.exitCode != 0);
  QVERIFY2((none.err + none.out).contains("MANO_RIGHT.pkl"), qPrintable(none.err + none.out));
  QVERIFY(std::filesystem::exists(seq / "processed/hand_pose_solver/poses_m.npy"));  // the earlier result stays
}

void TestRunHands::calibrationWritesTheSubjectsShape() {
  test::TempDir dir("run-hands-calibrate");
  const auto root = test::copyTree(std::filesystem::path(HOCAP_TEST_DATA) / "synth_a", dir.path() / "root");
  const auto seq = test::sequenceIn(root);
  const auto shapeFile = root / "calibration/mano/subject_1.yaml";
  const auto truth = io::readManoBetasYaml(shapeFile);
  const auto r = test::runCli({"run", qs(seq), "--stages", "hand-detect,hand-triangulate,hand-calibrate"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
  const auto betas = io::readManoBetasYaml(shapeFile);
  QCOMPARE(betas.size(), std::size_t{10});
  double err = 0, norm = 0;
  for (std::size_t b = 0; b < 10; ++b) err += std::pow(betas[b] - truth[b], 2), norm += truth[b] * truth[b];
  qInfo("betas relative error %.2f (the mean shape: 1), first %.3f (true %.3f)", std::sqrt(err / norm), betas[0], truth[0]);
  // From 4-5 mm triangulated joints and depth the betas trade off (a swelling along the
  // normals looks much like a larger hand), so the check is on the shape they make: the
  // calibrated rest mesh must be far nearer the true one than the mean shape is. The
  // clean-point recovery of the betas within 10% is test_mano_fitter's.
  QVERIFY(std::sqrt(err / norm) < 0.8);
  const auto model = hands::loadManoModelFor(hands::HandSide::Right, {}, root);
  auto rest = [&](const std::vector<double>& b) {
    std::array<double, 10> a{};
    std::copy(b.begin(), b.end(), a.begin());
    return hands::shapeMano(model, a).vertices;
  };
  const auto trueRest = rest(truth);
  const double calibrated = (rest(betas) - trueRest).rowwise().norm().mean(), mean = (rest(std::vector<double>(10, 0.0)) - trueRest).rowwise().norm().mean();
  qInfo("rest mesh mean vertex error: calibrated %.2f mm, mean shape %.2f mm", 1000 * calibrated, 1000 * mean);
  QVERIFY(calibrated < 0.5 * mean);
  // The file it replaced is kept.
  bool backedUp = false;
  for (const auto& e : std::filesystem::recursive_directory_iterator(seq / "processed/backup/hand-calibrate"))
    backedUp |= e.path().filename() == "subject_1.yaml";
  QVERIFY(backedUp);
  // `all` leaves it out: a subject is calibrated once.
  const auto all = test::runCli({"run", qs(seq), "--stages", "all", "--frames", "0:2"});
  QVERIFY(!(all.out + all.err).contains("hand-calibrate"));
}

QTEST_GUILESS_MAIN(TestRunHands)
#include "test_run_hands.moc"
