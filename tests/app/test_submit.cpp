// hocap submit / hocap jobs on a real single-node Slurm (slurmctld, slurmd and munge from
// Debian's packages, started for this test by tests/fixtures/local_slurm.sh): two recordings in
// 4 chunks each, one chunk cancelled while it runs, and the merged result against a local run
// of the same stages: outside the chunks' overlap frames, poses within 0.5 mm and 0.1 deg.
#include <QtTest>
#include <cmath>
#include <nlohmann/json.hpp>

#include "io/npy.h"
#include "test_support.h"

using namespace hocap;
namespace fs = std::filesystem;

class TestSubmit : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void chunkedRunMatchesALocalRun();
  void dryRunSubmitsNothing();
  void badInputIsRefused();
  void cleanupTestCase();

 private:
  QTemporaryDir tmp_;
  fs::path slurmDir_;
  std::vector<fs::path> cluster_, local_;
};

namespace {

const QString kStages = "object-init,object-track,hand-triangulate,hand-fit,joint";
constexpr int kChunk = 8, kOverlap = 3;

test::ProcessResult sh(const QStringList& args, int timeoutMs = 120000) {
  QProcess p;
  p.start(args.front(), args.mid(1));
  p.waitForFinished(timeoutMs);
  return {p.exitCode(), QString::fromUtf8(p.readAllStandardOutput()), QString::fromUtf8(p.readAllStandardError())};
}

std::vector<float> floats(const fs::path& p) { return io::readNpy(p).values<float>(); }

// The angle between two xyzw quaternions, stable near zero: |q1 - q2| = 2 sin(angle / 4).
double angleDeg(const float* a, const float* b) {
  double dot = 0, d2 = 0;
  for (int i = 0; i < 4; ++i) dot += double(a[i]) * b[i];
  const double s = dot < 0 ? -1 : 1;
  for (int i = 0; i < 4; ++i) d2 += std::pow(double(a[i]) - s * b[i], 2);
  return 4 * std::asin(std::min(1.0, std::sqrt(d2) / 2)) * 180 / M_PI;
}

}  // namespace

void TestSubmit::initTestCase() {
  QVERIFY(tmp_.isValid());
  slurmDir_ = fs::path(tmp_.path().toStdString()) / "slurm";
  const auto up = sh({"bash", QString(HOCAP_FIXTURES) + "/local_slurm.sh", "start", test::qs(slurmDir_)});
  QVERIFY2(up.exitCode == 0, qPrintable("local Slurm did not start (packaging/setup.sh installs slurm-wlm and munge): " + up.err));
  qputenv("SLURM_CONF", up.out.trimmed().toUtf8());
  for (const char* name : {"synth_a", "synth_b"}) {
    const fs::path from = fs::path(HOCAP_TEST_DATA) / name;
    for (const char* where : {"cluster", "local"}) fs::create_directories(fs::path(tmp_.path().toStdString()) / where);
    cluster_.push_back(test::sequenceIn(test::copyTree(from, fs::path(tmp_.path().toStdString()) / "cluster" / name)));
    local_.push_back(test::sequenceIn(test::copyTree(from, fs::path(tmp_.path().toStdString()) / "local" / name)));
  }
}

void TestSubmit::chunkedRunMatchesALocalRun() {
  for (const auto& seq : local_) {
    // One thread, as each Slurm task runs: hand-fit's frames warm-start in a chain per thread.
    const auto r = test::runCli({"run", test::qs(seq), "--stages", kStages, "--threads", "1"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  }
  QElapsedTimer clock;
  clock.start();
  const auto sub = test::runCli({"submit", test::qs(cluster_[0]), test::qs(cluster_[1]), "--stages", kStages, "--chunk-frames", QString::number(kChunk),
                                 "--overlap", QString::number(kOverlap), "--retries", "2", "--json"});
  QVERIFY2(sub.exitCode == 0, qPrintable(sub.err));
  const auto jobs = nlohmann::json::parse(sub.out.toStdString())["jobs"];
  QCOMPARE(jobs.size(), std::size_t{2});
  QCOMPARE(jobs[0]["chunks"].get<int>(), 4);
  QCOMPARE(jobs[0]["groups"].size(), std::size_t{3});  // hand-triangulate | object-init,object-track (chunks) | hand-fit,joint
  QVERIFY(jobs[0]["groups"][1]["chunked"].get<bool>());

  // Cancel chunk 1 of the first recording's chunked group once it runs (a killed task, as a lost
  // node would be). The group is submitted by the finish job of the one before.
  const fs::path plan = fs::path(jobs[0]["folder"].get<std::string>()) / "plan.json";
  std::string array;
  bool killed = false;
  for (int i = 0; i < 30000 && !killed; ++i) {
    if (array.empty() && fs::exists(plan))
      try {
        const auto p = nlohmann::json::parse(test::readText(plan));
        for (const auto& e : p["slurm"])
          if (e["group"].get<int>() == 1) array = e["array_job"].get<std::string>();
      } catch (const std::exception&) {
      }  // being replaced
    // Slurm opens the task's log as it starts it: cancelled then, the run is under way (its
    // chunks take about a second here, too short to catch through squeue).
    if (!array.empty() && fs::exists(plan.parent_path() / "logs" / ("g1_1_" + array + ".log"))) {
      QCOMPARE(sh({"scancel", QString::fromStdString(array) + "_1"}).exitCode, 0);
      killed = true;
    }
    QTest::qWait(5);
  }
  if (!killed) {
    qWarning("array '%s', plan %s", array.c_str(), plan.string().c_str());
    if (fs::exists(plan.parent_path() / "logs"))
      for (const auto& e : fs::directory_iterator(plan.parent_path() / "logs")) qWarning("log %s", e.path().filename().string().c_str());
  }
  QVERIFY2(killed, "chunk 1 was seen running and cancelled");

  for (const auto& seq : cluster_) {
    const auto w = test::runCli({"jobs", test::qs(seq), "--wait", "240", "--json"});
    QVERIFY2(w.exitCode == 0, qPrintable(w.out + w.err));
    const auto s = nlohmann::json::parse(w.out.toStdString());
    QCOMPARE(s["state"].get<std::string>(), std::string("done"));
    for (const auto& g : s["groups"])
      for (const auto& t : g["tasks"]) QCOMPARE(t["state"].get<std::string>(), std::string("finished"));
    if (seq == cluster_[0]) {
      QCOMPARE(s["groups"][1]["tasks"][1]["attempts"].get<int>(), 2);  // cancelled, then resubmitted once
      QCOMPARE(s["groups"][1]["tasks"][0]["attempts"].get<int>(), 1);  // a finished chunk is not redone
      // Only the cancelled chunk went to Slurm again, and chunk 0 ran once.
      const auto p = nlohmann::json::parse(test::readText(plan));
      std::vector<std::vector<int>> submissions;
      for (const auto& e : p["slurm"])
        if (e["group"].get<int>() == 1) submissions.push_back(e["tasks"].get<std::vector<int>>());
      QCOMPARE(submissions.size(), std::size_t{2});
      QCOMPARE(submissions[1], std::vector<int>{1});
      int chunk0Logs = 0;
      for (const auto& e : fs::directory_iterator(plan.parent_path() / "logs")) chunk0Logs += e.path().filename().string().rfind("g1_0_", 0) == 0;
      QCOMPARE(chunk0Logs, 1);
    }
    // Human-readable too, and it names the chunks.
    const auto text = test::runCli({"jobs", test::qs(seq)});
    QVERIFY(text.out.contains("frames 8:16"));
  }
  qInfo("2 recordings x 4 chunks through Slurm, one chunk cancelled and retried: %.1f s", static_cast<double>(clock.elapsed()) / 1000.0);

  // Outside the overlap around each chunk boundary, the merged result is the local run's: the
  // chunked object-track, and the joint stage run after it on the merged poses.
  for (std::size_t s = 0; s < 2; ++s) {
    for (const char* folder : {"object_pose_solver", "joint_pose_solver"}) {
      const fs::path a = cluster_[s] / "processed" / folder, b = local_[s] / "processed" / folder;
      const auto oa = floats(a / "poses_o.npy"), ob = floats(b / "poses_o.npy");
      const int N = 30, K = static_cast<int>(oa.size() / (N * 7));
      QCOMPARE(oa.size(), ob.size());
      double maxMm = 0, maxDeg = 0, maxOverlapMm = 0;
      int compared = 0;
      for (int f = 0; f < N; ++f) {
        bool nearBoundary = false;
        for (int boundary = kChunk; boundary < N; boundary += kChunk) nearBoundary |= f >= boundary - kOverlap && f < boundary + kOverlap;
        for (int k = 0; k < K; ++k) {
          const float* pa = &oa[static_cast<std::size_t>((k * N + f) * 7)];
          const float* pb = &ob[static_cast<std::size_t>((k * N + f) * 7)];
          if (pa[4] == -1 && pb[4] == -1) continue;
          const double mm = 1000 * std::sqrt(std::pow(pa[4] - pb[4], 2) + std::pow(pa[5] - pb[5], 2) + std::pow(pa[6] - pb[6], 2));
          if (nearBoundary) {
            maxOverlapMm = std::max(maxOverlapMm, mm);
            continue;
          }
          maxMm = std::max(maxMm, mm);
          maxDeg = std::max(maxDeg, angleDeg(pa, pb));
          ++compared;
        }
      }
      qInfo("recording %zu, %s: %d object poses compared outside the overlaps: max %.4f mm, %.4f deg (in the overlaps max %.4f mm)", s, folder,
            compared, maxMm, maxDeg, maxOverlapMm);
      QVERIFY(compared > 0);
      QVERIFY(maxMm < 0.5);
      QVERIFY(maxDeg < 0.1);
    }
    const auto ja = floats(cluster_[s] / "processed" / "joint_pose_solver" / "joints_3d.npy");
    const auto jb = floats(local_[s] / "processed" / "joint_pose_solver" / "joints_3d.npy");
    QCOMPARE(ja.size(), jb.size());
    // The joint stage's contact terms magnify the object poses' micrometre differences inside the
    // overlaps (up to 8 mm at a chunk's first core frame); outside them it agrees.
    double maxJointMm = 0, maxJointOverlapMm = 0;
    const std::size_t perFrame = 21 * 3, N = 30;
    for (std::size_t i = 0; i < ja.size(); ++i) {
      const int f = static_cast<int>((i / perFrame) % N);
      bool nearBoundary = false;
      for (int boundary = kChunk; boundary < 30; boundary += kChunk) nearBoundary |= f >= boundary - kOverlap && f < boundary + kOverlap;
      (nearBoundary ? maxJointOverlapMm : maxJointMm) = std::max(nearBoundary ? maxJointOverlapMm : maxJointMm, 1000.0 * std::abs(ja[i] - jb[i]));
    }
    qInfo("recording %zu: hand joints after the joint stage, max coordinate difference %.4f mm outside the overlaps (%.4f mm in them)", s, maxJointMm,
          maxJointOverlapMm);
    QVERIFY(maxJointMm < 0.5);
    // The merge records what it put together.
    const auto run = nlohmann::json::parse(test::readText(cluster_[s] / "processed" / "object_pose_solver" / "run.json"));
    QCOMPARE(run["chunks"].size(), std::size_t{4});
    QCOMPARE(run["missing_frames"].size(), std::size_t{0});
  }
}

void TestSubmit::dryRunSubmitsNothing() {
  const auto before = sh({"squeue", "-h", "-r", "-o", "%i"}).out;
  const auto r = test::runCli({"submit", test::qs(cluster_[1]), "--stages", "segment,object-init,object-track,hololens", "--chunk-frames", "10", "--dry-run"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  QVERIFY(r.out.contains("#SBATCH --array") == false);  // the array is given at submission
  QVERIFY(r.out.contains("--frames \"${FRAMES[$k]}\""));
  QVERIFY(r.out.contains("FRAMES=( 0:18 2:28 12:30 )"));  // 10-frame chunks and 8 frames of overlap
  QVERIFY(r.out.contains(" jobs "));                       // the finish jobs
  QVERIFY(r.out.contains("--stages segment --threads"));  // a whole-sequence stage, once
  QCOMPARE(sh({"squeue", "-h", "-r", "-o", "%i"}).out, before);
  // Whole-sequence stages alone, the chunked ones together: segment | object-init,object-track | hololens.
  const auto plan = nlohmann::json::parse(test::readText(fs::path(r.out.section('\n', 0, 0).mid(2).toStdString()).parent_path() / "plan.json"));
  QCOMPARE(plan["groups"].size(), std::size_t{3});
  QCOMPARE(plan["groups"][1]["stages"].size(), std::size_t{2});
  QVERIFY(!plan["groups"][0]["chunked"].get<bool>());
}

void TestSubmit::badInputIsRefused() {
  const auto r = test::runCli({"submit", test::qs(fs::path(tmp_.path().toStdString()) / "nothing"), "--stages", "object-init"});
  QCOMPARE(r.exitCode, 2);
  QVERIFY(r.err.contains("nothing"));
  const auto s = test::runCli({"submit", test::qs(cluster_[0]), "--stages", "no-such-stage"});
  QCOMPARE(s.exitCode, 2);
  const auto j = test::runCli({"jobs", test::qs(local_[0])});
  QCOMPARE(j.exitCode, 2);
  QVERIFY(j.err.contains("no job"));
}

void TestSubmit::cleanupTestCase() { sh({"bash", QString(HOCAP_FIXTURES) + "/local_slurm.sh", "stop", test::qs(slurmDir_)}); }

QTEST_MAIN(TestSubmit)
#include "test_submit.moc"
