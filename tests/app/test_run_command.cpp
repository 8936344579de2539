// `hocap run` on a synthetic recording: segment (import), object-init (RANSAC fusion of the
// simulated per-view estimates) and object-track (SDF tracking) against the ground truth;
// range runs change only their frames and back up what they replace; bad inputs become
// per-frame failures, never a crash.
#include <QtTest>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "geometry/se3.h"
#include "objects/object_registry.h"
#include "io/annotation_files.h"
#include "io/mesh_io.h"
#include "io/pose_text.h"
#include "io/sequence.h"
#include "test_support.h"

using namespace hocap;
using test::qs;

class TestRunCommand : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void objectPosesBeatInitialisation();
  void reprojectionBelowPaper();
  void provenanceAndQuality();
  void rangeRunChangesOnlyItsFrames();
  void badInputsArePerFrameFailures();
  void builtinInitialisationWithoutEstimates();
  void symmetricObjectFusedUpToItsSymmetry();
  void usage();

 private:
  std::unique_ptr<test::TempDir> dir_;
  std::filesystem::path seq_;
};

namespace {

struct Errors {
  std::vector<double> rotDeg, transMm;
};

Errors poseErrors(const std::vector<float>& est, const std::vector<float>& gt, std::size_t count) {
  Errors e;
  for (std::size_t i = 0; i < count; ++i) {
    const auto a = io::poseFromXyzwT(est.data() + i * 7), b = io::poseFromXyzwT(gt.data() + i * 7);
    e.rotDeg.push_back(geometry::rotationAngle(a.linear(), b.linear()) * 180 / M_PI);
    e.transMm.push_back((a.translation() - b.translation()).norm() * 1000);
  }
  return e;
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Mean distance in pixels between mesh vertices projected with the estimate and with the truth,
// over the RealSense views and frames where the object is in front of the camera.
double reprojectionPx(const io::Sequence& s, const std::vector<float>& est, const std::vector<float>& gt) {
  double sum = 0;
  long n = 0;
  const int N = s.numFrames();
  for (std::size_t k = 0; k < s.objects.size(); ++k) {
    const auto mesh = io::loadMesh(s.objects[k].cleaned_mesh);
    for (int f = 0; f < N; ++f) {
      const auto a = io::poseFromXyzwT(est.data() + (k * N + f) * 7), b = io::poseFromXyzwT(gt.data() + (k * N + f) * 7);
      for (const auto& cam : s.realsense) {
        const Eigen::Isometry3d cw = cam.world_from_cam->inverse();
        for (std::size_t v = 0; v < mesh.vertices.size(); v += 25) {
          const Eigen::Vector3d pa = cam.K * (cw * (a * mesh.vertices[v].cast<double>())), pb = cam.K * (cw * (b * mesh.vertices[v].cast<double>()));
          if (pb.z() <= 0.05) continue;
          const Eigen::Vector2d ua = pa.head<2>() / pa.z(), ub = pb.head<2>() / pb.z();
          if (ub.x() < 0 || ub.y() < 0 || ub.x() >= cam.width || ub.y() >= cam.height) continue;
          sum += (ua - ub).norm();
          ++n;
        }
      }
    }
  }
  return n ? sum / static_cast<double>(n) : 1e9;
}

}  // namespace

void TestRunCommand::initTestCase() {
  dir_ = std::make_unique<test::TempDir>("run");
  const auto root = test::copyTree(std::filesystem::path(HOCAP_TEST_DATA) / "synth_a", dir_->path() / "root");
  seq_ = test::sequenceIn(root);
  const auto r = test::runCli({"run", qs(seq_), "--stages", "segment,object-init,object-track", "--json"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
  const auto j = nlohmann::json::parse(r.out.toStdString());
  QCOMPARE(j["stages"].size(), std::size_t{3});
  for (const auto& s : j["stages"]) QVERIFY2(s["ok"].get<bool>(), qPrintable(QString::fromStdString(s.dump())));
}

void TestRunCommand::objectPosesBeatInitialisation() {
  const auto s = *io::loadSequence(seq_).sequence;
  const std::size_t count = s.objects.size() * static_cast<std::size_t>(s.numFrames());
  const auto gt = io::readPosesO(seq_ / "ground_truth/poses_o.npy").values<float>();
  const auto init = io::readPosesO(seq_ / "processed/fd_pose_solver/fd_poses_merged_raw.npy").values<float>();
  const auto track = io::readPosesO(seq_ / "processed/object_pose_solver/poses_o.npy").values<float>();
  const auto ei = poseErrors(init, gt, count), et = poseErrors(track, gt, count);
  const double rot = median(et.rotDeg), trans = median(et.transMm);
  qInfo("init: %.2f deg %.2f mm; tracked: %.2f deg %.2f mm (medians)", median(ei.rotDeg), median(ei.transMm), rot, trans);
  QVERIFY2(rot < 1.0, qPrintable(QString::number(rot)));
  QVERIFY2(trans < 2.0, qPrintable(QString::number(trans)));
  int better = 0;
  for (std::size_t i = 0; i < count; ++i) better += et.transMm[i] + 10 * et.rotDeg[i] < ei.transMm[i] + 10 * ei.rotDeg[i];
  QVERIFY2(better > 0.9 * static_cast<double>(count), qPrintable(QString("%1 of %2").arg(better).arg(count)));
}

void TestRunCommand::reprojectionBelowPaper() {
  const auto s = *io::loadSequence(seq_).sequence;
  const auto gt = io::readPosesO(seq_ / "ground_truth/poses_o.npy").values<float>();
  const double init = reprojectionPx(s, io::readPosesO(seq_ / "processed/fd_pose_solver/fd_poses_merged_raw.npy").values<float>(), gt);
  const double track = reprojectionPx(s, io::readPosesO(seq_ / "processed/object_pose_solver/poses_o.npy").values<float>(), gt);
  qInfo("mean reprojection: init %.2f px, tracked %.2f px (paper: 3.42)", init, track);
  QVERIFY(track < 3.42);
  QVERIFY(track < init);
}

void TestRunCommand::provenanceAndQuality() {
  for (const char* folder : {"segmentation", "fd_pose_solver", "object_pose_solver"}) {
    const auto run = nlohmann::json::parse(test::readText(seq_ / "processed" / folder / "run.json"));
    for (const char* key : {"stage", "version", "parameters", "inputs", "frames", "start", "end", "failures"}) QVERIFY2(run.contains(key), key);
    QCOMPARE(run["frames"][1].get<int>(), 30);
    const auto q = nlohmann::json::parse(test::readText(seq_ / "processed" / folder / "quality.json"));
    QCOMPARE(q["num_frames"].get<int>(), 30);
    QVERIFY(!q["tracks"].empty());
    for (const auto& [track, metrics] : q["tracks"].items())
      for (const auto& [metric, values] : metrics.items()) QCOMPARE(values.size(), std::size_t{30});
  }
  const auto q = nlohmann::json::parse(test::readText(seq_ / "processed/object_pose_solver/quality.json"));
  QCOMPARE(q["units"]["rms_sdf"].get<std::string>(), std::string("mm"));
  // numpy reads the result with the release's dtype and shape.
  const auto r = test::runPython("import sys, numpy as np; a = np.load(sys.argv[1]); assert a.shape == (2, 30, 7) and a.dtype == np.float32, (a.shape, a.dtype)",
                                 {qs(seq_ / "processed/object_pose_solver/poses_o.npy")});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
}

void TestRunCommand::rangeRunChangesOnlyItsFrames() {
  const auto path = seq_ / "processed/object_pose_solver/poses_o.npy";
  const auto before = io::readPosesO(path).values<float>();
  const auto r = test::runCli({"run", qs(seq_), "--stages", "object-track", "--frames", "10:20"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
  const auto after = io::readPosesO(path).values<float>();
  for (int k = 0; k < 2; ++k)
    for (int f = 0; f < 30; ++f) {
      if (f >= 10 && f < 20) continue;
      for (int i = 0; i < 7; ++i) QCOMPARE(after[(k * 30 + f) * 7 + i], before[(k * 30 + f) * 7 + i]);
    }
  bool backedUp = false;
  for (const auto& e : std::filesystem::recursive_directory_iterator(seq_ / "processed/backup/object-track"))
    backedUp |= e.path().filename() == "poses_o.npy";
  QVERIFY(backedUp);
  const auto run = nlohmann::json::parse(test::readText(seq_ / "processed/object_pose_solver/run.json"));
  QCOMPARE(run["frames"][0].get<int>(), 10);
  QCOMPARE(run["frames"][1].get<int>(), 20);
  const auto q = nlohmann::json::parse(test::readText(seq_ / "processed/object_pose_solver/quality.json"));
  QVERIFY(!q["tracks"]["S01_1"]["rms_sdf"][5].is_null());  // kept from the full run
}

void TestRunCommand::badInputsArePerFrameFailures() {
  test::TempDir dir("run-bad");
  const auto root = test::copyTree(std::filesystem::path(HOCAP_TEST_DATA) / "synth_a", dir.path() / "root");
  const auto seq = test::sequenceIn(root);
  const auto s = *io::loadSequence(seq).sequence;
  const auto obj = s.objects[0].id;
  const auto inCam = seq / "processed/fd_pose_solver" / obj / "ob_in_cam";
  // Frame 3: NaN in one view; frame 4: -1 in all but two views (fewer than 3); frame 5: garbage.
  test::writeText(inCam / s.realsense[0].serial / "000003.txt", "nan\nnan\nnan\nnan\nnan\nnan\nnan\n");
  for (std::size_t v = 2; v < s.realsense.size(); ++v)
    test::writeText(inCam / s.realsense[v].serial / "000004.txt", "-1\n-1\n-1\n-1\n-1\n-1\n-1\n");
  test::writeText(inCam / s.realsense[1].serial / "000005.txt", "not a pose\n");
  // Frame 6: every mask of the object gone: an empty cloud for the tracker.
  for (const auto& cam : s.realsense) {
    const auto m = seq / "processed/segmentation/sam2" / cam.serial / "mask" / "mask_000006.png";
    cv::Mat mask = cv::imread(m.string(), cv::IMREAD_GRAYSCALE);
    mask.setTo(0, mask == 1);
    cv::imwrite(m.string(), mask);
  }
  const auto r = test::runCli({"run", qs(seq), "--stages", "object-init,object-track", "--json"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
  const auto init = nlohmann::json::parse(test::readText(seq / "processed/fd_pose_solver/run.json"));
  auto failed = [](const nlohmann::json& run, int frame, const std::string& word) {
    for (const auto& f : run["failures"])
      if (f["frame"].get<int>() == frame && f["reason"].get<std::string>().find(word) != std::string::npos) return true;
    return false;
  };
  QVERIFY2(failed(init, 3, "NaN"), qPrintable(QString::fromStdString(init["failures"].dump())));
  QVERIFY(failed(init, 4, "view"));
  QVERIFY(failed(init, 5, "not a number"));
  const auto track = nlohmann::json::parse(test::readText(seq / "processed/object_pose_solver/run.json"));
  QVERIFY2(failed(track, 6, "points"), qPrintable(QString::fromStdString(track["failures"].dump())));
  QCOMPARE(io::readPosesO(seq / "processed/object_pose_solver/poses_o.npy").shape[1], std::size_t{30});  // the other frames completed
  // A mesh with no faces: that object's frames fail, the other object's complete.
  test::writeText(s.objects[1].cleaned_mesh, "v 0 0 0\nv 1 0 0\n");
  const auto again = test::runCli({"run", qs(seq), "--stages", "object-track", "--json"});
  QVERIFY2(again.exitCode == 0, qPrintable(again.out + again.err));
  const auto track2 = nlohmann::json::parse(test::readText(seq / "processed/object_pose_solver/run.json"));
  QVERIFY(failed(track2, 0, "cleaned_mesh_10000.obj"));
}

void TestRunCommand::builtinInitialisationWithoutEstimates() {
  test::TempDir dir("run-builtin");
  const auto root = test::copyTree(std::filesystem::path(HOCAP_TEST_DATA) / "synth_clean", dir.path() / "root");
  const auto seq = test::sequenceIn(root);
  const auto s = *io::loadSequence(seq).sequence;
  std::filesystem::remove_all(seq / "processed/fd_pose_solver" / s.objects[0].id);  // no estimator ran for it
  const auto r = test::runCli({"run", qs(seq), "--stages", "segment,object-init"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
  const int N = s.numFrames();
  const auto gt = io::readPosesO(seq / "ground_truth/poses_o.npy").values<float>();
  const auto init = io::readPosesO(seq / "processed/fd_pose_solver/fd_poses_merged_raw.npy").values<float>();
  const auto e = poseErrors(std::vector<float>(init.begin(), init.begin() + N * 7), std::vector<float>(gt.begin(), gt.begin() + N * 7), static_cast<std::size_t>(N));
  qInfo("built-in initialisation of %s: %.2f deg, %.2f mm (medians)", s.objects[0].id.c_str(), median(e.rotDeg), median(e.transMm));
  QVERIFY(median(e.rotDeg) < 3.0);
  QVERIFY(median(e.transMm) < 5.0);
}

// Object 0 as a bottle whose per-view trackers each settled on their own angle about its z
// axis (each view's ob_in_cam turned by a different angle): registered as continuous:z, object-init
// fuses every view up to the symmetry; with no symmetry registered the views disagree and the
// frames fall back. run.json says which symmetry was used.
void TestRunCommand::symmetricObjectFusedUpToItsSymmetry() {
  test::TempDir dir("run-symmetry");
  const auto root = test::copyTree(std::filesystem::path(HOCAP_TEST_DATA) / "synth_a", dir.path() / "root");
  const auto seq = test::sequenceIn(root);
  const auto s = *io::loadSequence(seq).sequence;
  const int N = s.numFrames();
  const auto id = s.objects[0].id;
  const auto inCam = seq / "processed/fd_pose_solver" / id / "ob_in_cam";
  for (std::size_t v = 0; v < s.realsense.size(); ++v) {
    const Eigen::Matrix3d spin = Eigen::AngleAxisd(0.7 + 0.83 * static_cast<double>(v), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    for (int f = 0; f < N; ++f) {
      const auto file = inCam / s.realsense[v].serial / (io::frameId(f) + ".txt");
      auto pose = io::readPoseText(file).pose;
      if (!pose) continue;
      pose->linear() = pose->linear() * spin;
      test::writeText(file, io::formatPoseText(pose));
    }
  }
  const QByteArray old = qgetenv("HOCAP_REGISTRY");
  const auto registry = dir.path() / "objects.sqlite";
  qputenv("HOCAP_REGISTRY", test::qs(registry).toUtf8());
  const auto gt = io::readPosesO(seq / "ground_truth/poses_o.npy").values<float>();
  const auto fuse = [&](int& keptOrFailed) {
    const auto r = test::runCli({"run", qs(seq), "--stages", "object-init", "--json"});
    if (r.exitCode != 0) qWarning("%s", qPrintable(r.out + r.err));
    const auto run = nlohmann::json::parse(test::readText(seq / "processed/fd_pose_solver/run.json"));
    keptOrFailed = 0;
    for (const auto& f : run["failures"])
      if (f["track"] == id) ++keptOrFailed;
    return run;
  };
  int literalFallbacks = 0, symmetricFallbacks = 0;
  const auto literal = fuse(literalFallbacks);
  QCOMPARE(literal["parameters"]["symmetry"][id].get<std::string>(), std::string("none"));
  QVERIFY(!std::filesystem::exists(registry));  // a run creates no registry
  QVERIFY2(literalFallbacks > N / 2, qPrintable(QString::number(literalFallbacks)));
  {
    objects::ObjectRegistry reg(registry);
    auto r = reg.find(id);
    if (!r) r = reg.add({id, id, {}, s.objects[0].cleaned_mesh, {}, {}, 1.0, {}, {}});
    r->symmetry = objects::parseSymmetry("continuous:z");
    reg.update(*r);
  }
  const auto symmetric = fuse(symmetricFallbacks);
  if (old.isEmpty()) qunsetenv("HOCAP_REGISTRY");
  else qputenv("HOCAP_REGISTRY", old);
  QCOMPARE(symmetric["parameters"]["symmetry"][id].get<std::string>(), std::string("continuous:z"));
  QVERIFY2(symmetricFallbacks <= N / 10, qPrintable(QString("%1 of %2 frames fell back").arg(symmetricFallbacks).arg(N)));
  const auto init = io::readPosesO(seq / "processed/fd_pose_solver/fd_poses_merged_raw.npy").values<float>();
  std::vector<double> err;
  const auto bottle = objects::parseSymmetry("continuous:z");
  for (int f = 0; f < N; ++f) {
    const auto a = io::poseFromXyzwT(init.data() + f * 7), b = io::poseFromXyzwT(gt.data() + f * 7);
    err.push_back(objects::symmetricAngle(a.linear(), b.linear(), bottle) * 180 / M_PI);
  }
  qInfo("symmetric fusion of %s: %.2f deg median (up to z); fell back on %d frames, %d without the symmetry", id.c_str(), median(err),
        symmetricFallbacks, literalFallbacks);
  QVERIFY(median(err) < 3.0);
}

void TestRunCommand::usage() {
  QCOMPARE(test::runCli({"run", qs(seq_), "--frames", "20:10"}).exitCode, 2);
  QCOMPARE(test::runCli({"run", qs(seq_), "--stages", "teleport"}).exitCode, 2);
  QCOMPARE(test::runCli({"run", "/nonexistent"}).exitCode, 2);
  // object-track without initial poses: the stage fails, exit 1, nothing overwritten.
  test::TempDir dir("run-noinit");
  const auto root = test::copyTree(std::filesystem::path(HOCAP_TEST_DATA) / "synth_clean", dir.path() / "root");
  const auto r = test::runCli({"run", qs(test::sequenceIn(root)), "--stages", "object-track"});
  QCOMPARE(r.exitCode, 1);
  QVERIFY(r.out.contains("object-init"));
}

QTEST_GUILESS_MAIN(TestRunCommand)
#include "test_run_command.moc"
