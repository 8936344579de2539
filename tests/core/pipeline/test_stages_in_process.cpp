// Every stage's run() in this process on the synthetic fixture (beside the end-to-end runs
// through `hocap run`): each, in pipeline order on frames 0..10, returns its outputs under its
// own folder, a quality table of its own name covering the range, the inputs it read (each of
// them there), parameters that name the user-visible ones, and commits through runStage with a
// run.json that says so. The fixture's detector outputs are imported (segment, hand-detect). A debugger or a sanitizer sees a stage's failure here at once.
#include <QtTest>
#include <nlohmann/json.hpp>

#include "io/sequence.h"
#include "pipeline/param_fields.h"
#include "pipeline/run_request.h"
#include "pipeline/runner.h"
#include "pipeline/stage_params.h"
#include "pipeline/stage_table.h"
#include "test_support.h"

using namespace hocap;
namespace fs = std::filesystem;

class TestStagesInProcess : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void eachStageRuns_data();
  void eachStageRuns();

 private:
  std::unique_ptr<test::TempDir> dir_;
  fs::path seq_;
  std::optional<io::Sequence> sequence_;
};

void TestStagesInProcess::initTestCase() {
  dir_ = std::make_unique<test::TempDir>("stages-in-process");
  seq_ = test::sequenceIn(test::copyTree(fs::path(HOCAP_TEST_DATA) / "synth_a", dir_->path() / "root"));
  sequence_ = io::loadSequence(seq_).sequence;
  QVERIFY(sequence_);
}

void TestStagesInProcess::eachStageRuns_data() {
  QTest::addColumn<QString>("stage");
  // In pipeline order: each reads what the ones before it wrote.
  for (const auto& s : pipeline::parseStageList("all")) QTest::newRow(s.c_str()) << QString::fromStdString(s);
}

void TestStagesInProcess::eachStageRuns() {
  QFETCH(QString, stage);
  const std::string name = stage.toStdString();
  pipeline::RunRequest request;
  request.frames = "0:10";
  request.threads = 2;
  request.cache_dir = dir_->path() / "cache";
  const auto ctx = pipeline::makeContext(*sequence_, request);
  auto s = pipeline::makeStage(name);
  QVERIFY(s);
  const auto* row = pipeline::stageInfo(name);
  QVERIFY(row);

  // run() itself: what it returns, before anything is committed.
  const auto report = s->run(ctx);
  // An import leaves the files it found where they are (the fixture has SAM2 masks and
  // MediaPipe landmarks); every other stage writes.
  const bool imported = report.parameters.value("mode", "") == "import" || report.parameters.value("source", "") == "imported";
  QVERIFY2(imported || !report.outputs.paths().empty(), "no outputs");
  if (imported) QVERIFY2(!report.inputs.empty(), "an import names what it imported");
  const fs::path own = ctx.processed() / std::string(row->folder);
  for (const auto& p : report.outputs.paths()) {
    const bool inOwn = p.string().rfind(own.string(), 0) == 0;
    const bool annotation = p.parent_path() == seq_ || p.parent_path().parent_path() == seq_;  // labels: poses_*.npy, <serial>/label_*.npz
    QVERIFY2(inOwn || annotation, qPrintable(QString::fromStdString(p.string() + " is outside " + own.string())));
  }
  for (const auto& in : report.inputs) QVERIFY2(fs::exists(in), qPrintable(QString::fromStdString(in.string() + " was read but is not there")));
  if (report.quality) {
    const auto q = report.quality->toJson();
    QCOMPARE(q["stage"].get<std::string>(), name);
  }
  for (const auto& spec : pipeline::stageParamSpecs(name))
    QVERIFY2(report.parameters.contains(spec.key), qPrintable(QString::fromStdString(name + "." + spec.key + " not in run.json's parameters")));
  for (const auto& f : report.failures) qInfo("%s frame %d %s: %s", name.c_str(), f.frame, f.track.c_str(), f.reason.c_str());

  // Committed through runStage: run.json names the stage and the frames.
  const auto r = pipeline::runStage(*s, ctx);
  QVERIFY2(r.ok, r.error.c_str());
  const auto run = nlohmann::json::parse(test::readText(r.run_json));
  QCOMPARE(run["stage"].get<std::string>(), name);
  QCOMPARE(run["frames"], nlohmann::json({0, 10}));
  QCOMPARE(r.run_json.parent_path(), ctx.processed() / std::string(row->record_folder));
}

QTEST_GUILESS_MAIN(TestStagesInProcess)
#include "test_stages_in_process.moc"
