// A job's plan.json lies in the recording, where anyone may edit it: every key the job reads is
// checked when the plan is opened (a missing key read from a const json is undefined
// behaviour, a mistyped one an exception far from the file), and the merge writes only into
// the recording the job folder lies in.
#include <QtTest>
#include <nlohmann/json.hpp>

#include "io/format_error.h"
#include "pipeline/cluster_job.h"
#include "test_support.h"

using namespace hocap;
namespace fs = std::filesystem;

class TestClusterPlan : public QObject {
  Q_OBJECT
 private slots:
  void aGoodPlanOpens();
  void hostilePlanRefused_data();
  void hostilePlanRefused();
  void mergeOnlyIntoItsOwnRecording();
};

namespace {

nlohmann::json goodPlan(const fs::path& seq) {
  auto plan = nlohmann::json::parse(R"({"job": "j1", "state": "submitted", "retries": 0, "num_frames": 10,
    "chunks": [{"index": 0, "frames": [0, 7], "core": [0, 5]}, {"index": 1, "frames": [3, 10], "core": [5, 10]}],
    "groups": [{"stages": ["object-track"], "chunked": true, "state": "waiting", "attempts": {"1": 1}}],
    "slurm": [{"group": 0, "tasks": [0, 1], "array_job": "17", "finish_job": "18", "submitted": "now"}]})");
  plan["sequence"] = seq.string();
  return plan;
}

fs::path writePlan(const fs::path& seq, const std::string& text) {
  const fs::path file = seq / "processed/jobs/j1/plan.json";
  test::writeText(file, text);
  return file;
}

pipeline::CommandResult noSlurm(const std::vector<std::string>&) { return {1, ""}; }

}  // namespace

void TestClusterPlan::aGoodPlanOpens() {
  test::TempDir dir("cluster-plan");
  writePlan(dir.path(), goodPlan(dir.path()).dump());
  const auto job = pipeline::ClusterJob::open(dir.path(), "j1");
  QCOMPARE(job.groups(), 1);
  QCOMPARE(job.tasks(0), 2);
  QCOMPARE(job.status(noSlurm)["groups"][0]["tasks"].size(), std::size_t{2});
}

void TestClusterPlan::hostilePlanRefused_data() {
  QTest::addColumn<QString>("pointer");  // a JSON pointer into the good plan
  QTest::addColumn<QString>("value");    // its new value; "-" removes it
  QTest::addColumn<QString>("words");
  QTest::newRow("no groups") << "/groups" << "-" << "groups";
  QTest::newRow("chunked as text") << "/groups/0/chunked" << R"("yes")" << "chunked";
  QTest::newRow("stages not names") << "/groups/0/stages" << "[1]" << "stages";
  QTest::newRow("attempts as text") << "/groups/0/attempts/1" << R"("x")" << "attempts.1";
  QTest::newRow("attempts wrap") << "/groups/0/attempts/1" << "4294967297" << "attempts.1";
  QTest::newRow("retries as text") << "/retries" << R"("2")" << "retries";
  QTest::newRow("job leaves its folder") << "/job" << R"("../../x")" << "not its folder's name";
  QTest::newRow("chunk index wraps to 0") << "/chunks/0/index" << "4294967296" << "chunks[0].index";
  QTest::newRow("chunk core reversed") << "/chunks/1/core" << "[9, 2]" << "chunks[1].core";
  QTest::newRow("chunk frames not a range") << "/chunks/1/frames" << "3" << "chunks[1].frames";
  QTest::newRow("slurm group as text") << "/slurm/0/group" << R"("0")" << "slurm[0].group";
  QTest::newRow("slurm job id a number") << "/slurm/0/array_job" << "17" << "slurm[0]";
  QTest::newRow("sequence a number") << "/sequence" << "5" << "sequence";
  QTest::newRow("deep nesting") << "/state" << QString(100000, '[') + QString(100000, ']') << "nests deeper";
}

void TestClusterPlan::hostilePlanRefused() {
  QFETCH(QString, pointer);
  QFETCH(QString, value);
  QFETCH(QString, words);
  test::TempDir dir("cluster-plan-hostile");
  auto plan = goodPlan(dir.path());
  const nlohmann::json::json_pointer at(pointer.toStdString());
  std::string text;
  if (value == "-") {
    plan[at.parent_pointer()].erase(at.back());
    text = plan.dump();
  } else if (value.startsWith("[[[")) {
    plan[at] = "MARK";
    text = plan.dump();
    text.replace(text.find("\"MARK\""), 6, value.toStdString());
  } else {
    plan[at] = nlohmann::json::parse(value.toStdString());
    text = plan.dump();
  }
  const auto file = writePlan(dir.path(), text);
  try {
    pipeline::ClusterJob::open(dir.path(), "j1");
    QFAIL(qPrintable("opened: " + pointer + " = " + value.left(40)));
  } catch (const io::FormatError& e) {
    QCOMPARE(e.file(), file);
    QVERIFY2(QString(e.what()).contains(words), e.what());
  }
}

// A finish job merges the chunks into plan.json's "sequence": a plan naming another recording
// must not have it write there.
void TestClusterPlan::mergeOnlyIntoItsOwnRecording() {
  test::TempDir dir("cluster-plan-merge");
  const fs::path seq = dir.path() / "rec", other = dir.path() / "other";
  fs::create_directories(other);
  auto plan = goodPlan(other);
  plan["groups"][0]["state"] = "queued";
  const auto file = writePlan(seq, plan.dump());
  auto job = pipeline::ClusterJob::open(seq, "j1");
  std::string summary;
  try {
    job.finishGroup(0, noSlurm, summary);
    QFAIL("merged into another recording");
  } catch (const io::FormatError& e) {
    QCOMPARE(e.file(), file);
    QVERIFY2(QString(e.what()).contains("is not the recording it lies in"), e.what());
  }
}

QTEST_APPLESS_MAIN(TestClusterPlan)
#include "test_cluster_plan.moc"
