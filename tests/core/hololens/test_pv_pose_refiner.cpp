// PV camera pose refinement (PvPoseRefiner through `hocap run --stages hololens`) on a
// synthetic recording: the scene at its ground-truth poses is aligned to the PV view, starting
// from the raw head-tracker poses (1 cm / 1 deg of independent jitter per frame). The refined
// poses must be nearer the truth than the raw ones, and the objects projected with them land
// within a few pixels of where the true PV pose puts them. Bad input: per-frame failures, and
// a clear error without the raw poses or without the PV camera.
#include <QtTest>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "geometry/pinhole_camera.h"
#include "hololens/pv_pose_refiner.h"
#include "io/annotation_files.h"
#include "io/mesh_io.h"
#include "io/npy.h"
#include "io/sequence.h"
#include "test_support.h"

using namespace hocap;
using test::qs;

class TestPvPoseRefiner : public QObject {
  Q_OBJECT
 private slots:
  void smoothingFillsGapsAndIgnoresOutliers();
  void refinedPosesNearerTruthThanRaw();
  void badFramesArePerFrameFailures();
  void missingRawPosesStopTheStage();
};

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 1e9;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

struct PoseErrors {
  double rotDeg = 0, transMm = 0, px = 0;
};

// Median rotation and translation error of `poses` against the true PV poses, and the mean
// distance (px) between the objects' vertices (at their true poses) projected with `poses`
// and with the true PV poses.
PoseErrors errorsAgainstTruth(const std::filesystem::path& seqDir, const std::vector<Eigen::Isometry3d>& poses) {
  const auto load = io::loadSequence(seqDir);
  const auto& seq = *load.sequence;
  const auto gt = io::readPosesPv(seqDir / "ground_truth/poses_pv.npy");
  const int N = static_cast<int>(gt.size()), K = static_cast<int>(seq.objects.size());
  const auto objects = io::readPosesO(seqDir / "ground_truth/poses_o.npy", K, N).values<float>();
  std::vector<io::TriangleMesh> meshes;
  for (const auto& o : seq.objects) meshes.push_back(io::loadMesh(o.cleaned_mesh));
  std::vector<double> rot, trans;
  double px = 0;
  long n = 0;
  for (int f = 0; f < N; ++f) {
    const auto& a = gt[static_cast<std::size_t>(f)];
    const auto& b = poses[static_cast<std::size_t>(f)];
    rot.push_back(Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180 / M_PI);
    trans.push_back((a.translation() - b.translation()).norm() * 1000);
    const geometry::PinholeCamera truth{seq.hololens->K, a, seq.hololens->width, seq.hololens->height};
    const geometry::PinholeCamera got{seq.hololens->K, b, seq.hololens->width, seq.hololens->height};
    for (int k = 0; k < K; ++k) {
      const Eigen::Isometry3d worldFromObject = io::poseFromXyzwT(objects.data() + (static_cast<std::size_t>(k) * N + f) * 7);
      const auto& v = meshes[static_cast<std::size_t>(k)].vertices;
      for (std::size_t i = 0; i < v.size(); i += 7) {
        const Eigen::Vector3d w = worldFromObject * v[i].cast<double>();
        const auto pa = truth.projectWorld(w), pb = got.projectWorld(w);
        if (!pa || !pb || !truth.inFrustum(w)) continue;
        px += (pa->head<2>() - pb->head<2>()).norm();
        ++n;
      }
    }
  }
  return {median(rot), median(trans), px / static_cast<double>(std::max(1L, n))};
}

// A private copy of synth_a with the true object and hand poses where the object-track and
// hand-fit stages would have written theirs.
std::filesystem::path preparedCopy(const test::TempDir& dir) {
  const auto root = test::copyTree(std::filesystem::path(HOCAP_TEST_DATA) / "synth_a", dir.path() / "root");
  const auto seq = test::sequenceIn(root);
  std::filesystem::create_directories(seq / "processed/object_pose_solver");
  std::filesystem::create_directories(seq / "processed/hand_pose_solver");
  std::filesystem::copy_file(seq / "ground_truth/poses_o.npy", seq / "processed/object_pose_solver/poses_o.npy");
  std::filesystem::copy_file(seq / "ground_truth/poses_m.npy", seq / "processed/hand_pose_solver/poses_m.npy");
  return seq;
}

Eigen::Isometry3d poseAt(double t) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = Eigen::AngleAxisd(0.3 * std::sin(t), Eigen::Vector3d(0.2, 1, 0.3).normalized()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(0.05 * std::sin(0.7 * t), -0.6, 0.6 + 0.02 * t);
  return p;
}

}  // namespace

void TestPvPoseRefiner::smoothingFillsGapsAndIgnoresOutliers() {
  // A smooth trajectory with one frame missing and one frame 10 cm off.
  std::vector<std::optional<Eigen::Isometry3d>> poses;
  for (int f = 0; f < 40; ++f) poses.push_back(poseAt(f / 30.0));
  const auto truth = poses;
  poses[12].reset();
  poses[20]->translation().x() += 0.1;
  const std::vector<double> weights(40, 1.0);
  const auto s = hololens::PvPoseRefiner::smooth(poses, weights, 8, 4.0, 3 * M_PI / 180, 0.04);
  for (int f = 0; f < 40; ++f) {
    QVERIFY(s[static_cast<std::size_t>(f)].has_value());
    const double dt = (s[static_cast<std::size_t>(f)]->translation() - truth[static_cast<std::size_t>(f)]->translation()).norm();
    const double dr = Eigen::AngleAxisd(s[static_cast<std::size_t>(f)]->linear().transpose() * truth[static_cast<std::size_t>(f)]->linear()).angle();
    QVERIFY2(dt < 1e-3 && dr < 2e-3, qPrintable(QString("frame %1: %2 m, %3 rad").arg(f).arg(dt).arg(dr)));
  }
}

void TestPvPoseRefiner::refinedPosesNearerTruthThanRaw() {
  test::TempDir dir("pv-refine");
  const auto seq = preparedCopy(dir);
  QElapsedTimer timer;
  timer.start();
  const auto r = test::runCli({"run", qs(seq), "--stages", "hololens"});
  const double seconds = static_cast<double>(timer.elapsed()) / 1000.0;
  QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
  const auto rawPoses = io::readPosesPv(seq / "holo_pv_poses_raw.npy");
  const auto refinedPoses = io::readPosesPv(seq / "processed/holo_pose_solver/poses_pv.npy", 30);
  const auto raw = errorsAgainstTruth(seq, rawPoses), refined = errorsAgainstTruth(seq, refinedPoses);
  qInfo("raw: median %.3f deg %.2f mm, objects %.2f px; refined: median %.3f deg %.2f mm, objects %.2f px (%.1f s)", raw.rotDeg,
        raw.transMm, raw.px, refined.rotDeg, refined.transMm, refined.px, seconds);
  QVERIFY(refined.rotDeg < raw.rotDeg);
  QVERIFY(refined.transMm < raw.transMm);
  QVERIFY2(refined.px < 5.0, qPrintable(QString::number(refined.px)));

  // Per-frame quality: the overlap with the PV masks grows.
  const auto quality = nlohmann::json::parse(test::readText(seq / "processed/holo_pose_solver/quality.json"));
  const auto& track = quality["tracks"]["hololens_kv5h72"];
  double before = 0, after = 0;
  int n = 0;
  for (int f = 0; f < 30; ++f) {
    if (track["iou_before"][f].is_null() || track["iou_after"][f].is_null()) continue;
    before += track["iou_before"][f].get<double>();
    after += track["iou_after"][f].get<double>();
    ++n;
  }
  QVERIFY(n > 20);
  qInfo("mask IoU before %.3f after %.3f", before / n, after / n);
  QVERIFY(after > before);
  QCOMPARE(quality["units"]["edge_px"].get<std::string>(), std::string("px"));

  // A range run changes only its frames.
  io::writePosesPv(seq / "processed/holo_pose_solver/poses_pv.npy", rawPoses);
  const auto range = test::runCli({"run", qs(seq), "--stages", "hololens", "--frames", "10:20", "--threads", "1"});
  QVERIFY2(range.exitCode == 0, qPrintable(range.err + range.out));
  const auto ranged = io::readPosesPv(seq / "processed/holo_pose_solver/poses_pv.npy", 30);
  for (int f = 0; f < 30; ++f) {
    const double moved = (ranged[static_cast<std::size_t>(f)].matrix() - rawPoses[static_cast<std::size_t>(f)].matrix()).norm();
    if (f < 10 || f >= 20) QVERIFY2(moved < 1e-6, qPrintable(QString("frame %1 moved").arg(f)));
    else QVERIFY2(moved > 1e-4, qPrintable(QString("frame %1 kept").arg(f)));
  }
}

void TestPvPoseRefiner::badFramesArePerFrameFailures() {
  test::TempDir dir("pv-refine-bad");
  const auto seq = preparedCopy(dir);
  // Frame 5 without its image and mask, frame 6's mask not an image, frame 7's raw pose not a
  // number, and the other sign of the same rotation in every odd frame's quaternion.
  std::filesystem::remove(seq / "hololens_kv5h72/color_000005.jpg");
  std::filesystem::remove(seq / "processed/segmentation/sam2/hololens_kv5h72/mask/mask_000005.png");
  test::writeText(seq / "processed/segmentation/sam2/hololens_kv5h72/mask/mask_000006.png", "not a png");
  auto raw = io::readNpy(seq / "holo_pv_poses_raw.npy");
  auto values = raw.values<float>();
  for (int f = 1; f < 30; f += 2)
    for (int k = 0; k < 4; ++k) values[static_cast<std::size_t>(f) * 7 + k] *= -1;
  for (int k = 0; k < 7; ++k) values[7 * 7 + k] = std::numeric_limits<float>::quiet_NaN();
  io::writeNpy(seq / "holo_pv_poses_raw.npy", io::NpyArray::from<float>({30, 7}, values));

  const auto r = test::runCli({"run", qs(seq), "--stages", "hololens"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
  const auto run = nlohmann::json::parse(test::readText(seq / "processed/holo_pose_solver/run.json"));
  bool frame5 = false;
  for (const auto& f : run["failures"]) frame5 |= f["frame"].get<int>() == 5;
  QVERIFY2(frame5, qPrintable(QString::fromStdString(run["failures"].dump())));
  const auto poses = io::readPosesPv(seq / "processed/holo_pose_solver/poses_pv.npy", 30);
  for (const auto& p : poses) QVERIFY(hololens::validPose(p));
  const auto e = errorsAgainstTruth(seq, poses);
  qInfo("with bad frames: median %.3f deg %.2f mm, objects %.2f px", e.rotDeg, e.transMm, e.px);
  QVERIFY(e.px < 6.0);

  // No objects or hands at all: every frame keeps its smoothed raw pose, nothing crashes.
  std::filesystem::remove(seq / "processed/object_pose_solver/poses_o.npy");
  std::filesystem::remove(seq / "processed/hand_pose_solver/poses_m.npy");
  const auto empty = test::runCli({"run", qs(seq), "--stages", "hololens"});
  QVERIFY2(empty.exitCode == 0, qPrintable(empty.err + empty.out));
  for (const auto& p : io::readPosesPv(seq / "processed/holo_pose_solver/poses_pv.npy", 30)) QVERIFY(hololens::validPose(p));
}

void TestPvPoseRefiner::missingRawPosesStopTheStage() {
  test::TempDir dir("pv-refine-none");
  const auto seq = preparedCopy(dir);
  std::filesystem::remove(seq / "holo_pv_poses_raw.npy");
  const auto r = test::runCli({"run", qs(seq), "--stages", "hololens"});
  QVERIFY(r.exitCode != 0);
  QVERIFY2((r.err + r.out).contains("holo_pv_poses_raw.npy"), qPrintable(r.err + r.out));
  QVERIFY(!std::filesystem::exists(seq / "processed/holo_pose_solver/poses_pv.npy"));

  // Without the PV camera's calibration there is no HoloLens camera to refine.
  io::writePosesPv(seq / "holo_pv_poses_raw.npy", io::readPosesPv(seq / "ground_truth/poses_pv.npy"));
  std::filesystem::remove(seq.parent_path().parent_path() / "calibration/intrinsics/hololens_kv5h72.yaml");
  const auto noCamera = test::runCli({"run", qs(seq), "--stages", "hololens"});
  QVERIFY(noCamera.exitCode != 0);
  QVERIFY2((noCamera.err + noCamera.out).contains("no HoloLens camera"), qPrintable(noCamera.err + noCamera.out));
  QVERIFY2((noCamera.err + noCamera.out).contains("hololens_kv5h72.yaml"), qPrintable(noCamera.err + noCamera.out));
}

QTEST_GUILESS_MAIN(TestPvPoseRefiner)
#include "test_pv_pose_refiner.moc"
