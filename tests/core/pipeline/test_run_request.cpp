// One run request for every door: the stage table agrees with the stages it makes (names,
// folders, record folders, `all`, chunks), makeContext turns a request into the context every
// setting reaches, refuses what `hocap run` refuses with the same words, and runOptions hands a
// request on to a cluster job's `hocap run` unchanged.
#include <QtTest>

#include "io/sequence.h"
#include "pipeline/chunk_plan.h"
#include "pipeline/run_request.h"
#include "pipeline/runner.h"
#include "pipeline/stage_table.h"
#include "test_support.h"

using namespace hocap;
namespace fs = std::filesystem;

class TestRunRequest : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void tableAgreesWithItsStages();
  void requestReachesTheContext();
  void badRequestsAreRefused_data();
  void badRequestsAreRefused();
  void runOptionsCarryTheRequest();

 private:
  std::optional<io::Sequence> seq_;
};

namespace {
template <typename F>
std::string errorOf(F f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}
}  // namespace

void TestRunRequest::initTestCase() {
  seq_ = io::loadSequence(test::sequenceIn(fs::path(HOCAP_TEST_DATA) / "synth_a")).sequence;
  QVERIFY(seq_);
}

void TestRunRequest::tableAgreesWithItsStages() {
  std::vector<std::string> names;
  for (const auto& row : pipeline::stageTable()) {
    names.emplace_back(row.name);
    const auto stage = pipeline::makeStage(std::string(row.name));
    QVERIFY2(stage, std::string(row.name).c_str());
    QCOMPARE(stage->name(), std::string(row.name));
    QCOMPARE(stage->folder(), std::string(row.folder));
    QCOMPARE(stage->recordFolder(), std::string(row.record_folder));
    QCOMPARE(pipeline::runsInChunks(stage->name()), row.in_chunks);
  }
  QCOMPARE(pipeline::stageOrder(), names);
  const auto all = pipeline::parseStageList("all");
  QVERIFY(std::find(all.begin(), all.end(), "hand-calibrate") == all.end());
  QCOMPARE(all.size(), names.size() - 1);
  // Named in any order, run in the table's.
  QCOMPARE(pipeline::parseStageList("joint,segment"), (std::vector<std::string>{"segment", "joint"}));
  const auto e = errorOf([] { pipeline::parseStageList("segment,nope"); });
  QVERIFY2(e.find("unknown stage 'nope'") != std::string::npos && e.find(pipeline::stageNamesText()) != std::string::npos, e.c_str());
  QVERIFY(pipeline::stageNamesText().find("hand-calibrate") != std::string::npos);
}

void TestRunRequest::requestReachesTheContext() {
  test::TempDir dir("run-request");
  pipeline::RunRequest r;
  r.frames = "3:9";
  r.threads = 3;
  r.workspace = dir.path() / "ws";
  r.masks = "studio";
  r.registry = dir.path() / "objects.sqlite";
  r.redetect = r.overwrite = true;
  r.hand_window = 4;
  r.mano_dir = dir.path() / "mano";
  r.cache_dir = dir.path() / "cache";
  r.params["object-track"]["smoothness"] = 0.002;
  r.workers = {"segmenter=/bin/true --flag"};
  r.worker_timeout_s = 2.5;
  const auto ctx = pipeline::makeContext(*seq_, r);
  QCOMPARE(ctx.sequence, &*seq_);
  QCOMPARE(ctx.root, r.workspace);
  QCOMPARE(ctx.frames.begin, 3);
  QCOMPARE(ctx.frames.end, 9);
  QCOMPARE(ctx.threads, 3);
  QCOMPARE(ctx.mask_source, std::string("studio"));
  QCOMPARE(ctx.registry, r.registry);
  QVERIFY(ctx.redetect && ctx.overwrite);
  QCOMPARE(ctx.hand_window, 4);
  QCOMPARE(ctx.mano_dir, r.mano_dir);
  QCOMPARE(ctx.cache_dir, r.cache_dir);
  QCOMPARE(ctx.params, r.params);
  QCOMPARE(ctx.workers.size(), std::size_t{1});
  QCOMPARE(ctx.workers[0].command, (std::vector<std::string>{"/bin/true", "--flag"}));
  QCOMPARE(ctx.workers[0].request_timeout.count(), 2500);
  QCOMPARE(ctx.workers[0].stderr_log, r.workspace / "processed/workers/segmenter.log");
  // The defaults: every frame, one thread per core, the recording's own folder, masks auto.
  const auto d = pipeline::makeContext(*seq_, {});
  QCOMPARE(d.frames.size(), seq_->numFrames());
  QVERIFY(d.threads >= 1);
  QCOMPARE(d.root, seq_->folder);
  QVERIFY(d.mask_source.empty());
  QVERIFY(!d.cache_dir.empty());
  // `all` for this recording: it has a HoloLens, so hololens stays.
  const auto run = pipeline::prepareRun(*seq_, {});
  QCOMPARE(run.stages, pipeline::parseStageList("all"));
}

void TestRunRequest::badRequestsAreRefused_data() {
  QTest::addColumn<QString>("what");
  QTest::addColumn<QString>("message");
  QTest::newRow("frames") << "frames" << "10:5";
  QTest::newRow("masks") << "masks" << "--masks";
  QTest::newRow("param") << "param" << "no-such-key";
  QTest::newRow("worker kind") << "worker kind" << "expected KIND=COMMAND";
  QTest::newRow("worker command") << "worker command" << "--worker";
  QTest::newRow("hand window") << "hand window" << "--hand-window";
  QTest::newRow("stages") << "stages" << "unknown stage";
}

void TestRunRequest::badRequestsAreRefused() {
  QFETCH(QString, what);
  QFETCH(QString, message);
  pipeline::RunRequest r;
  if (what == "frames") r.frames = "10:5";
  if (what == "masks") r.masks = "sam3";
  if (what == "param") r.params["object-track"]["no-such-key"] = 1;
  if (what == "worker kind") r.workers = {"painter=/bin/true"};
  if (what == "worker command") r.workers = {"segmenter=/no/such/worker"};
  if (what == "hand window") r.hand_window = 31;
  if (what == "stages") r.stages = "segment,paint";
  const auto e = errorOf([&] { pipeline::prepareRun(*seq_, r); });
  QVERIFY2(e.find(message.toStdString()) != std::string::npos, qPrintable(what + ": " + QString::fromStdString(e)));
}

void TestRunRequest::runOptionsCarryTheRequest() {
  pipeline::RunRequest r;
  QVERIFY(r.runOptions().empty());  // the defaults need no option
  r.params["object-track"]["smoothness"] = 0.002;
  r.params["segment"]["method"] = "grabcut";
  r.workers = {"segmenter=/opt/sam2/worker --large"};
  r.worker_timeout_s = 30;
  r.registry = "/labs/objects.sqlite";
  r.masks = "sam2";
  r.redetect = true;
  r.hand_window = 3;
  r.mano_dir = "/models/mano";
  const auto o = r.runOptions();
  const auto has = [&](const std::string& option, const std::string& value) {
    for (std::size_t i = 0; i + 1 < o.size(); ++i)
      if (o[i] == option && o[i + 1] == value) return true;
    return false;
  };
  QVERIFY(has("--param", "object-track.smoothness=0.002"));
  QVERIFY(has("--param", "segment.method=grabcut"));
  QVERIFY(has("--worker", "segmenter=/opt/sam2/worker --large"));
  QVERIFY(has("--worker-timeout", "30"));
  QVERIFY(has("--registry", "/labs/objects.sqlite"));
  QVERIFY(has("--masks", "sam2"));
  QVERIFY(has("--hand-window", "3"));
  QVERIFY(has("--mano-dir", "/models/mano"));
  QVERIFY(std::find(o.begin(), o.end(), "--redetect") != o.end());
  QVERIFY(std::find(o.begin(), o.end(), "--overwrite") == o.end());
}

QTEST_GUILESS_MAIN(TestRunRequest)
#include "test_run_request.moc"
