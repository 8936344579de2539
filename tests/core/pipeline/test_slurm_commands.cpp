// What hocap submit says to Slurm and reads back: the commands start without a shell (a
// recording's path is one argument whatever it holds), Slurm's printed ids and task lists
// parse as sites print them, and a plan written and read again is the same plan.
#include <QtTest>

#include "io/format_error.h"
#include "pipeline/command_runner.h"
#include "pipeline/job_plan.h"
#include "pipeline/job_scripts.h"
#include "pipeline/slurm_output.h"
#include "test_support.h"

using namespace hocap;
namespace fs = std::filesystem;

class TestSlurmCommands : public QObject {
  Q_OBJECT
 private slots:
  void argumentsReachTheProgramAsGiven();
  void exitCodesAndStartFailures();
  void parsableJobIds();
  void arrayTaskLists();
  void queuedTasksOfOurJobsOnly();
  void planRoundTrip();
  void scriptsQuoteWhatComesFromOutside();
};

void TestSlurmCommands::argumentsReachTheProgramAsGiven() {
  // Through a shell, $(...) would run and the quote would end the word.
  const std::vector<std::string> args{"printf", "[%s]", "$(echo no)", "it's", "a b", "*"};
  const auto r = pipeline::runCommand(args);
  QCOMPARE(r.exit_code, 0);
  QCOMPARE(QString::fromStdString(r.out), QString("[$(echo no)][it's][a b][*]"));
}

void TestSlurmCommands::exitCodesAndStartFailures() {
  const auto failing = pipeline::runCommand({"sh", "-c", "echo out; echo err >&2; exit 3"});
  QCOMPARE(failing.exit_code, 3);
  QVERIFY2(failing.out.find("out") != std::string::npos && failing.out.find("err") != std::string::npos, failing.out.c_str());
  const auto missing = pipeline::runCommand({"hocap-no-such-program-here"});
  QCOMPARE(missing.exit_code, 127);
  QVERIFY2(missing.out.find("hocap-no-such-program-here") != std::string::npos, missing.out.c_str());
  QCOMPARE(pipeline::runCommand({}).exit_code, 127);
}

void TestSlurmCommands::parsableJobIds() {
  QCOMPARE(pipeline::parsableJobId("17\n").value_or(""), std::string("17"));
  QCOMPARE(pipeline::parsableJobId("42;cluster-a\n").value_or(""), std::string("42"));
  // A site's job_submit plugin speaks first.
  QCOMPARE(pipeline::parsableJobId("sbatch: note: 3 jobs in queue\n99\n").value_or(""), std::string("99"));
  QVERIFY(!pipeline::parsableJobId("sbatch: error: Batch job submission failed\n"));
  QVERIFY(!pipeline::parsableJobId(""));
}

void TestSlurmCommands::arrayTaskLists() {
  QCOMPARE(pipeline::expandArrayTasks("3"), std::vector<int>{3});
  QCOMPARE(pipeline::expandArrayTasks("0-3"), (std::vector<int>{0, 1, 2, 3}));
  QCOMPARE(pipeline::expandArrayTasks("[0-2%1]"), (std::vector<int>{0, 1, 2}));
  QCOMPARE(pipeline::expandArrayTasks("[2-3,5]"), (std::vector<int>{2, 3, 5}));
  QCOMPARE(pipeline::expandArrayTasks("[x]"), std::vector<int>{});
}

void TestSlurmCommands::queuedTasksOfOurJobsOnly() {
  const auto q = pipeline::queuedTasks("17_[1-2] PENDING\n17_0 RUNNING\n18 PENDING\n99_1 RUNNING\ngarbage\n", {"17", "18"});
  QCOMPARE(q.size(), std::size_t{2});
  QCOMPARE(q.at("17").at(0), std::string("RUNNING"));
  QCOMPARE(q.at("17").at(2), std::string("PENDING"));
  QCOMPARE(q.at("18").at(0), std::string("PENDING"));
}

namespace {

pipeline::JobPlan samplePlan() {
  pipeline::JobPlan p;
  p.job = "20261222T000000Z";
  p.sequence = "/data/rec 1";
  p.num_frames = 10;
  p.created = "2026-12-22T00:00:00Z";
  p.hocap = "/opt/hocap/bin/hocap";
  p.chunk_frames = 5;
  p.overlap = 2;
  p.retries = 1;
  p.threads = 2;
  p.partition = "gpu";
  p.run_args = {"--param", "object-track.prior_weight=it's"};
  p.state = "submitted";
  p.chunks = pipeline::planChunks(10, 5, 2);
  p.groups.push_back({.stages = {"object-init", "object-track"}, .chunked = true, .state = "done", .attempts = {{1, 1}},
                      .summary = "group 0: merged", .merged_files = 4, .missing_frames = std::vector<pipeline::FrameRange>{{5, 7}}});
  pipeline::GroupPlan whole;
  whole.stages = {"hand-fit"};
  p.groups.push_back(whole);
  p.slurm.push_back({.group = 0, .tasks = {0, 1}, .array_job = "17", .finish_job = "18", .submitted = "2026-12-22T00:00:01Z"});
  p.finished = "2026-12-22T00:10:00Z";
  return p;
}

}  // namespace

void TestSlurmCommands::planRoundTrip() {
  const auto plan = samplePlan();
  const auto j = pipeline::toJson(plan);
  const auto again = pipeline::jobPlanFromJson(j, plan.job, "plan.json");
  QCOMPARE(pipeline::toJson(again).dump(), j.dump());
  QCOMPARE(again.tasks(0), 2);
  QCOMPARE(again.tasks(1), 1);
  QCOMPARE(again.groups[0].attempts.at(1), 1);
  QCOMPARE(again.groups[0].missing_frames->front(), (pipeline::FrameRange{5, 7}));
  // An attempts key that is no task number is named, not taken for task 0.
  auto bad = j;
  bad["groups"][0]["attempts"]["x1"] = 1;
  try {
    pipeline::jobPlanFromJson(bad, plan.job, "plan.json");
    QFAIL("a plan with attempts.x1 opened");
  } catch (const io::FormatError& e) {
    QVERIFY2(QString(e.what()).contains("attempts.x1"), e.what());
  }
}

void TestSlurmCommands::scriptsQuoteWhatComesFromOutside() {
  const auto plan = samplePlan();
  QCOMPARE(pipeline::shellQuote("it's"), std::string("'it'\\''s'"));
  const std::string g0 = pipeline::groupScriptText(plan, 0, "/data/rec 1/processed/jobs/j/g0");
  QVERIFY2(g0.find("'/data/rec 1'") != std::string::npos, g0.c_str());
  QVERIFY2(g0.find("'object-track.prior_weight=it'\\''s'") != std::string::npos, g0.c_str());
  QVERIFY2(g0.find("FRAMES=( 0:7 3:10 )") != std::string::npos, g0.c_str());
  QVERIFY2(g0.find("#SBATCH --partition=gpu") != std::string::npos, g0.c_str());
  // The script parses as bash reads it (bash -n).
  test::TempDir dir("slurm-scripts");
  const fs::path file = dir.path() / "g0.sbatch";
  test::writeText(file, g0);
  QCOMPARE(pipeline::runCommand({"bash", "-n", file.string()}).exit_code, 0);
  const std::string f1 = pipeline::finishScriptText(plan, 1);
  QVERIFY2(f1.find("jobs '/data/rec 1' --job 20261222T000000Z --finish 1") != std::string::npos, f1.c_str());
  QVERIFY2(f1.find("--no-requeue") != std::string::npos, f1.c_str());
}

QTEST_APPLESS_MAIN(TestSlurmCommands)
#include "test_slurm_commands.moc"
