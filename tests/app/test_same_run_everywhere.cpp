// One run request, every door: the same recording and settings (a segmenter worker, the sam2
// masks it writes, an object registry, a parameter) run from the pipeline panel (driven here
// under Xvfb), `hocap-studio --run`, `hocap run` and a `hocap submit` on a real local Slurm give
// byte-identical results. Only run.json's times, paths and input mtimes may differ.
#include <QtTest>
#include <QLabel>
#include <QPlainTextEdit>
#include <QPushButton>
#include <nlohmann/json.hpp>

#include <fstream>
#include <map>

#include "io/sequence.h"
#include "pipeline/run_request.h"
#include "pipeline/runner.h"
#include "pipeline/stage_params.h"
#include "pipeline_panel.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace hocap;
using test::qs;

namespace {

const QString kStages = "segment,object-init,object-track";
const char* const kParam = "object-track.smoothness=0.0002";

QString oracle() { return QString("segmenter=%1 %2/oracle_worker.py segmenter").arg(HOCAP_TEST_PYTHON, HOCAP_FIXTURES); }

test::ProcessResult sh(const QStringList& args, int timeoutMs = 120000) {
  QProcess p;
  p.start(args.front(), args.mid(1));
  p.waitForFinished(timeoutMs);
  return {p.exitCode(), QString::fromUtf8(p.readAllStandardOutput()), QString::fromUtf8(p.readAllStandardError())};
}

std::string bytesOf(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// What a run leaves under processed/, by relative path: every result file as its bytes, and
// run.json as what it says about the run (stage, frames, threads, parameters, outputs by name,
// failures) without its times and paths. The workers' logs and the cluster's own job folder are
// the door's, not the result.
std::map<std::string, std::string> resultsOf(const fs::path& seq) {
  std::map<std::string, std::string> out;
  const fs::path processed = seq / "processed";
  for (const auto& e : fs::recursive_directory_iterator(processed)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), processed).string();
    if (rel.rfind("jobs/", 0) == 0 || rel.rfind("workers/", 0) == 0 || rel.rfind("studio/", 0) == 0) continue;
    if (e.path().filename() == "run.json") {
      auto j = nlohmann::json::parse(bytesOf(e.path()));
      nlohmann::json outputs = nlohmann::json::array();
      for (const auto& o : j["outputs"]) outputs.push_back(fs::relative(o.get<std::string>(), seq).string());
      out[rel] = nlohmann::json{{"stage", j["stage"]}, {"frames", j["frames"]}, {"parameters", j["parameters"]},
                                {"outputs", outputs}, {"failures", j["failures"]}}.dump();
    } else {
      out[rel] = bytesOf(e.path());
    }
  }
  return out;
}

}  // namespace

class TestSameRunEverywhere : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void everyDoorGivesTheSameResults();
  void cleanupTestCase();

 private:
  fs::path copyRecording(const std::string& door);
  QStringList settings() const;

  std::unique_ptr<test::TempDir> dir_;
  fs::path registry_, slurmDir_;
  bool slurm_ = false;
};

void TestSameRunEverywhere::initTestCase() {
  dir_ = std::make_unique<test::TempDir>("same-run");
  // A registry of the run's own, not the build's default: the setting must reach every door.
  registry_ = dir_->path() / "registry" / "objects.sqlite";
  fs::create_directories(registry_.parent_path());
  // The recording's first object registered there as symmetric: a door that dropped
  // --registry would fuse without the symmetry (and record none in run.json), which the
  // comparison below would show.
  const auto add = test::runCli({"objects", "add", qs(fs::path(HOCAP_TEST_DATA) / "synth_a/models/S01_1/cleaned_mesh_10000.obj"), "--id", "S01_1",
                                 "--name", "synthetic S01_1", "--units", "m", "--symmetry", "discrete:z:2", "--registry", qs(registry_)});
  QVERIFY2(add.exitCode == 0, qPrintable(add.out + add.err));
  // The default registry, which no door may fall back to, holds nothing.
  qputenv("HOCAP_REGISTRY", QByteArray::fromStdString((dir_->path() / "no-such-registry.sqlite").string()));
  slurmDir_ = dir_->path() / "slurm";
  const auto up = sh({"bash", QString(HOCAP_FIXTURES) + "/local_slurm.sh", "start", qs(slurmDir_)});
  QVERIFY2(up.exitCode == 0, qPrintable("local Slurm did not start (packaging/setup.sh installs slurm-wlm and munge): " + up.err));
  qputenv("SLURM_CONF", up.out.trimmed().toUtf8());
  slurm_ = true;
}

fs::path TestSameRunEverywhere::copyRecording(const std::string& door) {
  const auto seq = test::sequenceIn(test::copyTree(fs::path(HOCAP_TEST_DATA) / "synth_a", dir_->path() / door));
  // The fixture's own sam2 masks would hide whether the worker ran: every door makes them.
  fs::remove_all(seq / "processed/segmentation/sam2");
  return seq;
}

// The settings as `hocap run`, `hocap submit` and `hocap-studio` all take them.
QStringList TestSameRunEverywhere::settings() const {
  return {"--worker", oracle(), "--masks", "sam2", "--registry", qs(registry_), "--param", kParam};
}

void TestSameRunEverywhere::everyDoorGivesTheSameResults() {
  // hocap run.
  const auto cliSeq = copyRecording("cli");
  const auto cli = test::runCli(QStringList{"run", qs(cliSeq), "--stages", kStages, "--threads", "1"} + settings());
  QVERIFY2(cli.exitCode == 0, qPrintable(cli.out + cli.err));
  const auto expected = resultsOf(cliSeq);
  QVERIFY(expected.count("segmentation/sam2/105322251564/mask/mask_000000.png"));
  QVERIFY(expected.count("object_pose_solver/poses_o.npy"));
  const auto run = nlohmann::json::parse(test::readText(cliSeq / "processed/segmentation/run.json"));
  QCOMPARE(run["parameters"]["mode"].get<std::string>(), std::string("worker"));
  const auto init = nlohmann::json::parse(test::readText(cliSeq / "processed/fd_pose_solver/run.json"));
  QVERIFY2(init["parameters"]["symmetry"]["S01_1"].get<std::string>() != "none", init["parameters"]["symmetry"].dump().c_str());

  const auto compare = [&](const fs::path& seq, const char* door) {
    const auto got = resultsOf(seq);
    for (const auto& [rel, bytes] : expected) {
      const auto it = got.find(rel);
      QVERIFY2(it != got.end(), qPrintable(QString("%1: %2 missing").arg(door, QString::fromStdString(rel))));
      QVERIFY2(it->second == bytes, qPrintable(QString("%1: %2 differs from hocap run's%3").arg(door, QString::fromStdString(rel),
                                               rel.ends_with("run.json") ? QString::fromStdString("\n" + it->second + "\n" + bytes) : QString())));
    }
    for (const auto& [rel, bytes] : got)
      QVERIFY2(expected.count(rel), qPrintable(QString("%1: %2 not written by hocap run").arg(door, QString::fromStdString(rel))));
    qInfo("%s: %zu files identical to hocap run's", door, got.size());
  };

  // The pipeline panel, in-process, its Run all pressed.
  {
    const auto seq = copyRecording("panel");
    const auto loaded = io::loadSequence(seq);
    QVERIFY(loaded.sequence);
    views::PipelinePanel panel;
    panel.setSequence(&*loaded.sequence, seq);
    pipeline::RunRequest settings;
    settings.workers = {oracle().toStdString()};
    settings.masks = "sam2";
    settings.registry = registry_;
    settings.threads = 1;
    pipeline::parseParamAssignment(kParam, settings.params);
    panel.setRunSettings(settings);
    const auto stages = kStages.split(',');
    for (const auto& s : pipeline::stageOrder()) panel.setStageChecked(s, stages.contains(QString::fromStdString(s)));
    panel.show();
    QVERIFY(QTest::qWaitForWindowExposed(&panel));
    // The settings are shown where the run starts.
    QVERIFY(panel.findChild<QLabel*>(QStringLiteral("workers"))->text().contains("oracle_worker.py"));
    bool finished = false, ok = false;
    connect(&panel, &views::PipelinePanel::jobFinished, this, [&](bool good, bool) { finished = true, ok = good; });
    QTest::mouseClick(panel.findChild<QPushButton*>(QStringLiteral("runAll")), Qt::LeftButton);
    QVERIFY(QTest::qWaitFor([&] { return finished; }, 300000));
    QVERIFY2(ok, qPrintable(panel.findChild<QPlainTextEdit*>(QStringLiteral("log"))->toPlainText()));
    compare(seq, "pipeline panel");
  }

  // hocap-studio SEQ --run, the window left to the annotator once the run has finished.
  {
    const auto seq = copyRecording("studio");
    QProcess p;
    p.start(QStringLiteral(HOCAP_STUDIO), QStringList{qs(seq), "--run", kStages, "--threads", "1"} + settings());
    QVERIFY(p.waitForStarted());
    QString err;
    const bool ended = QTest::qWaitFor([&] {
      p.waitForReadyRead(200);
      err += QString::fromUtf8(p.readAllStandardError());
      return err.contains("hocap-studio: run ") || p.state() == QProcess::NotRunning;
    }, 300000);
    p.terminate();
    if (!p.waitForFinished(10000)) p.kill();
    QVERIFY2(ended && err.contains("hocap-studio: run finished"), qPrintable(err));
    compare(seq, "hocap-studio --run");
  }

  // hocap submit: one chunk per group on the local Slurm, each job's `hocap run` asked the same.
  {
    const auto seq = copyRecording("cluster");
    const auto sub = test::runCli(QStringList{"submit", qs(seq), "--stages", kStages, "--chunk-frames", "1000", "--threads", "1"} + settings());
    QVERIFY2(sub.exitCode == 0, qPrintable(sub.out + sub.err));
    const auto w = test::runCli({"jobs", qs(seq), "--wait", "300", "--json"});
    QVERIFY2(w.exitCode == 0, qPrintable(w.out + w.err));
    compare(seq, "hocap submit");
  }
}

void TestSameRunEverywhere::cleanupTestCase() {
  if (slurm_) sh({"bash", QString(HOCAP_FIXTURES) + "/local_slurm.sh", "stop", qs(slurmDir_)});
}

QTEST_MAIN(TestSameRunEverywhere)
#include "test_same_run_everywhere.moc"
