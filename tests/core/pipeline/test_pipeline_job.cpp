// PipelineJob on the synthetic recording: stages run on the job's thread with progress and
// states, a cancel stops a running stage within a second and leaves the earlier results byte for
// byte, and a failing stage skips the ones after it.
#include <QtTest>
#include <QElapsedTimer>
#include <QThread>
#include <map>

#include "io/sequence.h"
#include "pipeline/pipeline_job.h"
#include "test_support.h"

using namespace hocap;
namespace fs = std::filesystem;

class TestPipelineJob : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void stagesFromFollowTheOrder();
  void twoQuickStagesReportProgress();
  void cancelStopsARunningStageQuickly();
  void failureSkipsTheLaterStages();
  void destructorCancels();

 private:
  pipeline::StageContext context(pipeline::FrameRange frames) const;

  std::unique_ptr<test::TempDir> dir_;
  fs::path seq_;
  std::optional<io::Sequence> sequence_;
};

namespace {

// Every file under `folder` with its bytes.
std::map<fs::path, std::string> contents(const fs::path& folder) {
  std::map<fs::path, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(folder))
    if (e.is_regular_file()) out[fs::relative(e.path(), folder)] = test::readText(e.path());
  return out;
}

class ThrowingStage : public pipeline::Stage {
 public:
  std::string name() const override { return "object-init"; }
  std::string folder() const override { return "fd_pose_solver"; }
  pipeline::StageReport run(const pipeline::StageContext&) override { throw std::runtime_error("simulated failure"); }
};

bool logHas(const pipeline::JobSnapshot& s, const std::string& text) {
  return std::any_of(s.log.begin(), s.log.end(), [&](const pipeline::JobLogLine& l) { return l.text.find(text) != std::string::npos; });
}

QString logText(const pipeline::JobSnapshot& s) {
  QString t;
  for (const auto& l : s.log) t += QString::fromStdString(l.time + "  " + l.text + "\n");
  return t;
}

}  // namespace

void TestPipelineJob::initTestCase() {
  dir_ = std::make_unique<test::TempDir>("pipeline_job");
  const auto root = test::copyTree(fs::path(HOCAP_TEST_DATA) / "synth_a", dir_->path() / "root");
  seq_ = test::sequenceIn(root);
  sequence_ = io::loadSequence(seq_).sequence;
  QVERIFY(sequence_);
  QVERIFY(sequence_->numFrames() >= 20);
}

pipeline::StageContext TestPipelineJob::context(pipeline::FrameRange frames) const {
  pipeline::StageContext ctx;
  ctx.sequence = &*sequence_;
  ctx.root = seq_;
  ctx.frames = frames;
  ctx.threads = 2;
  ctx.cache_dir = dir_->path() / "cache";  // shared by the tests: the SDF grids are baked once
  return ctx;
}

void TestPipelineJob::stagesFromFollowTheOrder() {
  const auto from = pipeline::stagesFrom("object-track");
  QVERIFY(!from.empty());
  QCOMPARE(from.front(), std::string("object-track"));
  QVERIFY(std::find(from.begin(), from.end(), "segment") == from.end());
  QVERIFY(std::find(from.begin(), from.end(), "hand-calibrate") == from.end());  // only on request, as with "all"
  QVERIFY(std::find(from.begin(), from.end(), "labels") != from.end());
  QCOMPARE(pipeline::stagesFrom("hand-calibrate").front(), std::string("hand-calibrate"));
  QCOMPARE(pipeline::stagesFrom("segment").size(), pipeline::parseStageList("all").size());
  QVERIFY(pipeline::stagesFrom("no-such-stage").empty());
}

void TestPipelineJob::twoQuickStagesReportProgress() {
  std::mutex m;
  std::vector<std::pair<std::string, pipeline::StageState>> changes;
  bool finishedOk = false;
  pipeline::PipelineJob::Callbacks cb;
  cb.stageChanged = [&](const pipeline::StageStatus& s) {
    std::lock_guard lock(m);
    changes.emplace_back(s.stage, s.state);
  };
  cb.finished = [&](bool ok, bool) { finishedOk = ok; };
  pipeline::PipelineJob job(std::vector<std::string>{"segment", "object-init"}, context({0, 30}), cb);
  QVERIFY(!job.snapshot().started);
  QElapsedTimer timer;
  timer.start();
  job.start();
  // Polled as the GUI does; the first poll sees the run under way, not finished.
  int polls = 0;
  while (!job.wait(std::chrono::milliseconds(20))) ++polls;
  const auto s = job.snapshot();
  qInfo("segment + object-init on 30 frames: %.2f s, %d polls", static_cast<double>(timer.elapsed()) / 1000, polls);
  QVERIFY2(s.ok, qPrintable(logText(s)));
  QVERIFY(s.finished && !s.cancelled && finishedOk);
  QCOMPARE(s.stages.size(), std::size_t{2});
  for (const auto& st : s.stages) {
    QCOMPARE(st.state, pipeline::StageState::Done);
    QVERIFY2(st.total > 0 && st.done == st.total, qPrintable(QString("%1 %2/%3").arg(st.stage.c_str()).arg(st.done).arg(st.total)));
    QVERIFY(!st.what.empty());
    QVERIFY(st.elapsed_s > 0);
    QVERIFY(st.result.ok && fs::exists(st.result.run_json));
  }
  QVERIFY(logHas(s, "segment: started") && logHas(s, "object-init: done in") && logHas(s, "run finished"));
  QVERIFY(!s.log.front().time.empty());
  // Each stage went waiting -> running -> done, one after the other.
  std::vector<std::pair<std::string, pipeline::StageState>> expected{{"segment", pipeline::StageState::Running},
                                                                     {"segment", pipeline::StageState::Done},
                                                                     {"object-init", pipeline::StageState::Running},
                                                                     {"object-init", pipeline::StageState::Done}};
  QVERIFY(changes == expected);
}

void TestPipelineJob::cancelStopsARunningStageQuickly() {
  // A complete object-track result first: the cancelled run must leave it as it was.
  {
    pipeline::PipelineJob first({"object-track"}, context({0, 30}));
    first.start();
    QVERIFY(first.wait(std::chrono::minutes(5)));
    QVERIFY2(first.snapshot().ok, qPrintable(logText(first.snapshot())));
  }
  const fs::path folder = seq_ / "processed/object_pose_solver";
  const auto before = contents(folder);
  QVERIFY(before.count("poses_o.npy") && before.count("run.json") && before.count("quality.json"));

  pipeline::PipelineJob job(std::vector<std::string>{"object-track", "hand-fit"}, context({0, 30}));
  job.start();
  // Cancel once the stage is well under way (past its setup, between frames).
  QElapsedTimer waited;
  waited.start();
  while (job.snapshot().stages[0].done < 2 && !job.finished() && waited.elapsed() < 60000) QThread::msleep(2);
  QVERIFY2(!job.finished(), "object-track finished before it could be cancelled");
  const auto atCancel = job.snapshot().stages[0];
  QElapsedTimer timer;
  timer.start();
  job.cancel();
  QVERIFY(job.wait(std::chrono::milliseconds(5000)));
  const double latencyMs = static_cast<double>(timer.nsecsElapsed()) / 1e6;
  qInfo("cancel latency: %.0f ms (object-track at frame %d of %d, %.2f s per frame so far)", latencyMs, atCancel.done, atCancel.total,
        atCancel.elapsed_s / std::max(1, atCancel.done));
  QVERIFY2(latencyMs < 1000, qPrintable(QString::number(latencyMs)));
  const auto s = job.snapshot();
  QVERIFY(s.finished && s.cancelled && !s.ok);
  QCOMPARE(s.stages[0].state, pipeline::StageState::Cancelled);
  QCOMPARE(s.stages[1].state, pipeline::StageState::Skipped);
  QVERIFY(logHas(s, "cancel requested") && logHas(s, "object-track: cancelled"));
  // The remaining-time estimate existed while it ran (from the frames' rate).
  QVERIFY(atCancel.remaining_s && *atCancel.remaining_s > 0);
  // Nothing committed: the earlier result files are byte-identical (last_failure.json is the
  // runner's note beside them, not a result).
  auto after = contents(folder);
  after.erase("last_failure.json");
  QCOMPARE(after.size(), before.size());
  for (const auto& [path, bytes] : before) QVERIFY2(after[path] == bytes, qPrintable(QString::fromStdString(path.string())));
}

void TestPipelineJob::failureSkipsTheLaterStages() {
  const fs::path segFolder = seq_ / "processed/segmentation";
  const auto segBefore = contents(segFolder);
  std::vector<std::unique_ptr<pipeline::Stage>> stages;
  stages.push_back(std::make_unique<ThrowingStage>());
  stages.push_back(pipeline::makeStage("segment"));
  stages.push_back(pipeline::makeStage("object-track"));
  bool finishedOk = true, finishedCancelled = true;
  pipeline::PipelineJob::Callbacks cb;
  cb.finished = [&](bool ok, bool cancelled) {
    finishedOk = ok;
    finishedCancelled = cancelled;
  };
  auto job = pipeline::PipelineJob::ofStages(std::move(stages), context({0, 5}), cb);
  job->start();
  job->wait();
  const auto s = job->snapshot();
  QVERIFY(!s.ok && !s.cancelled && !finishedOk && !finishedCancelled);
  QCOMPARE(s.stages[0].state, pipeline::StageState::Failed);
  QCOMPARE(s.stages[0].result.error, std::string("simulated failure"));
  QCOMPARE(s.stages[1].state, pipeline::StageState::Skipped);
  QCOMPARE(s.stages[2].state, pipeline::StageState::Skipped);
  QVERIFY(logHas(s, "object-init: FAILED") && logHas(s, "simulated failure") && logHas(s, "stopped after a failure"));
  QVERIFY(contents(segFolder) == segBefore);  // the skipped stage did not run

  // An unknown stage name fails in its turn, the same way.
  pipeline::PipelineJob unknown(std::vector<std::string>{"no-such-stage", "segment"}, context({0, 5}));
  unknown.start();
  QVERIFY(unknown.wait(std::chrono::minutes(1)));
  const auto u = unknown.snapshot();
  QCOMPARE(u.stages[0].state, pipeline::StageState::Failed);
  QCOMPARE(u.stages[1].state, pipeline::StageState::Skipped);
}

// Destroying a job mid-stage cancels it: the run ends cancelled (the destructor did not wait
// for the stage to finish), and the stage commits nothing.
void TestPipelineJob::destructorCancels() {
  const fs::path folder = seq_ / "processed/object_pose_solver";
  const auto before = fs::exists(folder) ? contents(folder) : std::map<fs::path, std::string>{};
  bool midStage = false, ended = false, endedOk = true, endedCancelled = false;
  pipeline::PipelineJob::Callbacks cb;
  cb.finished = [&](bool ok, bool cancelled) { ended = true, endedOk = ok, endedCancelled = cancelled; };
  {
    pipeline::PipelineJob job({"object-track"}, context({0, 30}), cb);
    job.start();
    QElapsedTimer waited;
    waited.start();
    while (job.snapshot().stages[0].done < 1 && !job.finished() && waited.elapsed() < 60000) QThread::msleep(2);
    midStage = !job.finished();
  }
  QVERIFY2(midStage, "object-track finished before the job could be destroyed mid-stage");
  QVERIFY2(ended && endedCancelled && !endedOk, "the destructor let the stage run to its end instead of cancelling it");
  // Nothing committed. last_failure.json, the runner's note beside the results, is left out on
  // both sides: it names the run's start to the second, and the earlier test's cancelled run
  // wrote one too, so it matched only when both runs started within one second.
  auto after = fs::exists(folder) ? contents(folder) : std::map<fs::path, std::string>{};
  auto expected = before;
  after.erase("last_failure.json");
  expected.erase("last_failure.json");
  QVERIFY(after == expected);
}

QTEST_MAIN(TestPipelineJob)
#include "test_pipeline_job.moc"
