// The pipeline panel on the synthetic recording: Run on a short range runs the checked stages
// with the bars reaching 100% while the UI thread keeps turning, Cancel stops a running stage,
// and the parameter fields are collected into the overrides a run carries.
#include <QtTest>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QLabel>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QTreeWidget>

#include "io/sequence.h"
#include "pipeline/run_request.h"
#include "pipeline/stage_params.h"
#include "pipeline_panel.h"
#include "test_support.h"

using namespace hocap;
namespace fs = std::filesystem;

class TestPipelinePanel : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void parametersAreCollected();
  void runOnRangeFillsTheBars();
  void cancelStopsTheRun();

 private:
  void setUp(views::PipelinePanel& panel, const std::vector<std::string>& stages);

  std::unique_ptr<test::TempDir> dir_;
  fs::path seq_;
  std::optional<io::Sequence> sequence_;
};

namespace {

QPushButton* button(views::PipelinePanel& p, const char* name) {
  auto* b = p.findChild<QPushButton*>(QString::fromLatin1(name));
  if (!b) qFatal("no button %s", name);
  return b;
}

QProgressBar* bar(views::PipelinePanel& p, const std::string& stage) {
  return p.findChild<QProgressBar*>(QString::fromStdString("progress:" + stage));
}

QString stateText(views::PipelinePanel& p, const std::string& stage) {
  auto* tree = p.findChild<QTreeWidget*>(QStringLiteral("stages"));
  const auto items = tree->findItems(QString::fromStdString(stage), Qt::MatchExactly, 0);
  return items.isEmpty() ? QString() : items.front()->text(1);
}

void saveScreenshot(QWidget& w, const QString& name) {
  if (const QString dir = qEnvironmentVariable("HOCAP_SCREENSHOT_DIR"); !dir.isEmpty()) w.grab().save(dir + "/" + name);
}

}  // namespace

void TestPipelinePanel::initTestCase() {
  dir_ = std::make_unique<test::TempDir>("pipeline_panel");
  const auto root = test::copyTree(fs::path(HOCAP_TEST_DATA) / "synth_a", dir_->path() / "root");
  seq_ = test::sequenceIn(root);
  sequence_ = io::loadSequence(seq_).sequence;
  QVERIFY(sequence_);
}

void TestPipelinePanel::setUp(views::PipelinePanel& panel, const std::vector<std::string>& stages) {
  panel.setSequence(&*sequence_, seq_);
  panel.setCacheDir(dir_->path() / "cache");
  for (const auto& s : pipeline::stageOrder()) panel.setStageChecked(s, std::find(stages.begin(), stages.end(), s) != stages.end());
  panel.resize(760, 820);
  panel.show();
  QVERIFY(QTest::qWaitForWindowExposed(&panel));
}

void TestPipelinePanel::parametersAreCollected() {
  views::PipelinePanel panel;
  setUp(panel, {"segment"});
  QVERIFY(panel.params().empty());  // the defaults carry no overrides
  const auto specs = pipeline::stageParamSpecs("object-track");
  QVERIFY(!specs.empty());
  const auto& spec = specs.front();
  auto* field = panel.findChild<QDoubleSpinBox*>(QString::fromStdString("param:" + spec.stage + "." + spec.key));
  QVERIFY(field);
  QCOMPARE(field->value(), spec.value.get<double>());
  QVERIFY(!field->text().contains(QStringLiteral("000000")));  // shortest form, not padded
  const double changed = std::min(spec.max, spec.value.get<double>() * 2 + 0.5);
  auto* label = panel.findChild<QLabel*>(QString::fromStdString("label:param:" + spec.stage + "." + spec.key));
  QVERIFY(label);
  QVERIFY(!label->property("changed").toBool());
  field->setValue(changed);
  QVERIFY(label->property("changed").toBool());  // shown as changed, with its default
  QVERIFY2(label->text().contains("default " + QString::fromStdString(spec.value.dump())), qPrintable(label->text()));
  const auto p = panel.params();
  QVERIFY2(p.contains(spec.stage) && p[spec.stage].contains(spec.key), p.dump().c_str());
  QCOMPARE(p[spec.stage][spec.key].get<double>(), changed);
  QCOMPARE(p.size(), std::size_t{1});
  pipeline::validateParams(p);  // the panel's values pass the same check as the CLI's
  // Every spec has a field.
  for (const auto& s : pipeline::stageParamSpecs())
    QVERIFY2(panel.findChild<QWidget*>(QString::fromStdString("param:" + s.stage + "." + s.key)), (s.stage + "." + s.key).c_str());
  QTest::mouseClick(button(panel, "resetParams"), Qt::LeftButton);
  QVERIFY(panel.params().empty());
  QCOMPARE(field->value(), spec.value.get<double>());
  QVERIFY(!label->property("changed").toBool());
}

void TestPipelinePanel::runOnRangeFillsTheBars() {
  views::PipelinePanel panel;
  setUp(panel, {"segment", "object-init"});
  QVERIFY(!button(panel, "runRange")->isEnabled());  // no range yet
  panel.setRange(0, 8);
  QVERIFY(button(panel, "runRange")->isEnabled());
  QVERIFY(button(panel, "runRange")->text().contains(QStringLiteral("0:8")));
  QVERIFY(panel.findChild<QLabel*>(QStringLiteral("range"))->text().contains(QStringLiteral("0:8")));
  QVERIFY(!button(panel, "cancel")->isEnabled());
  // An override travels with the run.
  const auto spec = pipeline::stageParamSpecs("object-track").front();
  panel.setParam(spec.stage, spec.key, std::min(spec.max, spec.value.get<double>() * 2 + 0.5));

  QSignalSpy started(&panel, &views::PipelinePanel::jobStarted);
  QSignalSpy stageDone(&panel, &views::PipelinePanel::stageFinished);
  QSignalSpy finished(&panel, &views::PipelinePanel::jobFinished);
  // The UI thread's longest pause while the job runs, from a fast timer's gaps.
  QElapsedTimer sinceTick;
  qint64 longestGap = 0;
  QTimer ticker;
  ticker.setInterval(5);
  connect(&ticker, &QTimer::timeout, [&] {
    longestGap = std::max(longestGap, sinceTick.restart());
  });
  QTest::mouseClick(button(panel, "runRange"), Qt::LeftButton);
  sinceTick.start();
  ticker.start();
  QCOMPARE(started.count(), 1);
  QVERIFY(panel.isRunning());
  QVERIFY(button(panel, "cancel")->isEnabled() && !button(panel, "runAll")->isEnabled());
  QVERIFY(finished.wait(120000));
  ticker.stop();
  const auto snap = panel.job()->snapshot();
  QString log;
  for (const auto& l : snap.log) log += QString::fromStdString(l.text) + "\n";
  QVERIFY2(finished.last().at(0).toBool(), qPrintable(log));
  QVERIFY(!finished.last().at(1).toBool());
  QCOMPARE(stageDone.count(), 2);
  QCOMPARE(stageDone.at(0).at(0).toString(), QStringLiteral("segment"));
  QCOMPARE(stageDone.at(1).at(0).toString(), QStringLiteral("object-init"));
  QVERIFY(stageDone.at(1).at(1).toBool());
  for (const std::string s : {"segment", "object-init"}) {
    QVERIFY(bar(panel, s));
    QCOMPARE(bar(panel, s)->value(), bar(panel, s)->maximum());
    QCOMPARE(stateText(panel, s), QStringLiteral("done"));
  }
  QCOMPARE(bar(panel, "object-track")->value(), 0);  // not in this run
  QCOMPARE(panel.job()->context().frames, (pipeline::FrameRange{0, 8}));
  QCOMPARE(panel.job()->context().params[spec.stage][spec.key].get<double>(), std::min(spec.max, spec.value.get<double>() * 2 + 0.5));
  QVERIFY(panel.job()->context().threads >= 1);
  const QString pane = panel.findChild<QPlainTextEdit*>(QStringLiteral("log"))->toPlainText();
  QVERIFY2(pane.contains(QStringLiteral("segment: started")) && pane.contains(QStringLiteral("object-init: done in")), qPrintable(pane));
  qInfo("run on 0:8: longest UI-thread gap %lld ms", static_cast<long long>(longestGap));
  QVERIFY2(longestGap < 500, qPrintable(QString::number(longestGap)));
  QVERIFY(button(panel, "runAll")->isEnabled() && !button(panel, "cancel")->isEnabled());
  panel.selectStage("object-init");
  QVERIFY(button(panel, "runFrom")->text().contains(QStringLiteral("object-init")));
  saveScreenshot(panel, QStringLiteral("pipeline_panel_done.png"));
}

void TestPipelinePanel::cancelStopsTheRun() {
  views::PipelinePanel panel;
  setUp(panel, {"object-track", "hand-fit"});
  QSignalSpy finished(&panel, &views::PipelinePanel::jobFinished);
  QSignalSpy stageDone(&panel, &views::PipelinePanel::stageFinished);
  // Needs object-init's poses on every frame first (the previous case ran it on a range only).
  {
    pipeline::RunRequest request;
    request.cache_dir = dir_->path() / "cache";
    pipeline::PipelineJob init({"object-init"}, pipeline::makeContext(*sequence_, request));
    init.start();
    QVERIFY(init.wait(std::chrono::minutes(5)));
    QVERIFY(init.snapshot().ok);
  }
  QTest::mouseClick(button(panel, "runAll"), Qt::LeftButton);
  QVERIFY(panel.isRunning());
  // Wait until the bar moves (the stage is past its setup), then cancel.
  QElapsedTimer waited;
  waited.start();
  while (bar(panel, "object-track")->value() == 0 && panel.isRunning() && waited.elapsed() < 60000) QTest::qWait(10);
  QVERIFY2(panel.isRunning(), "object-track finished before it could be cancelled");
  QVERIFY(stateText(panel, "object-track") == QStringLiteral("running"));
  saveScreenshot(panel, QStringLiteral("pipeline_panel_running.png"));
  QElapsedTimer timer;
  timer.start();
  QTest::mouseClick(button(panel, "cancel"), Qt::LeftButton);
  QVERIFY(finished.wait(5000));
  qInfo("cancel to jobFinished in the panel: %lld ms", static_cast<long long>(timer.elapsed()));
  QVERIFY(timer.elapsed() < 1200);  // < 1 s to stop, plus at most one 100 ms poll
  QVERIFY(!finished.last().at(0).toBool());
  QVERIFY(finished.last().at(1).toBool());
  QCOMPARE(stateText(panel, "object-track"), QStringLiteral("cancelled"));
  QCOMPARE(stateText(panel, "hand-fit"), QStringLiteral("skipped"));
  QCOMPARE(stageDone.count(), 1);
  QVERIFY(!stageDone.last().at(1).toBool());
  saveScreenshot(panel, QStringLiteral("pipeline_panel_cancelled.png"));
}

QTEST_MAIN(TestPipelinePanel)
#include "test_pipeline_panel.moc"
