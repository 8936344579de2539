// The pipeline's plumbing: half-open frame ranges, quality tables merged by range, outputs that
// back up what they replace and write nothing until committed.
#include <QtTest>

#include "io/format_error.h"
#include "pipeline/frame_range.h"
#include "pipeline/quality.h"
#include "pipeline/runner.h"
#include "pipeline/stage_outputs.h"
#include "test_support.h"

using namespace hocap;

class TestPipelineBasics : public QObject {
  Q_OBJECT
 private slots:
  void frameRanges();
  void qualityMergesByRange();
  void qualityFileOfAnotherShapeRefused();
  void outputsBackUpWhatTheyReplace();
  void stageLists();
};

void TestPipelineBasics::frameRanges() {
  const auto r = pipeline::parseFrameRange("120:181", 300);
  QCOMPARE(r.begin, 120);
  QCOMPARE(r.end, 181);
  QCOMPARE(r.size(), 61);  // 120..180
  QVERIFY(r.contains(180) && !r.contains(181));
  QCOMPARE(pipeline::parseFrameRange(":10", 300).begin, 0);
  QCOMPARE(pipeline::parseFrameRange("290:", 300).end, 300);
  for (const char* bad : {"10", "20:10", "5:5", "0:301", "-1:4", "a:b", "3:4x"})
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, pipeline::parseFrameRange(bad, 300));
}

void TestPipelineBasics::qualityMergesByRange() {
  pipeline::QualityTable old("object-track", 10);
  for (int f = 0; f < 10; ++f) old.set("G01_1", "rms_sdf", f, 1.0);
  pipeline::QualityTable fresh("object-track", 10);
  for (int f = 0; f < 10; ++f) fresh.set("G01_1", "rms_sdf", f, 2.0);
  fresh.set("G01_1", "rms_sdf", 4, std::nan(""));
  fresh.setUnit("rms_sdf", "mm");
  const auto merged = fresh.mergedOver(old, {3, 6});
  QCOMPARE(merged.get("G01_1", "rms_sdf", 2).value(), 1.0);
  QCOMPARE(merged.get("G01_1", "rms_sdf", 3).value(), 2.0);
  QVERIFY(!merged.get("G01_1", "rms_sdf", 4));  // NaN becomes null
  QCOMPARE(merged.get("G01_1", "rms_sdf", 6).value(), 1.0);
  const auto j = merged.toJson();
  QCOMPARE(j["units"]["rms_sdf"].get<std::string>(), std::string("mm"));
  QVERIFY(j["tracks"]["G01_1"]["rms_sdf"][4].is_null());
  QCOMPARE(j["num_frames"].get<int>(), 10);
  const auto back = pipeline::QualityTable::fromJson(j);
  QCOMPARE(back.get("G01_1", "rms_sdf", 5).value(), 2.0);
}

// quality.json as an earlier run, a chunk or another tool left it: each series is allocated
// num_frames long, so that count must be the recording's (or, unknown, within the file's
// longest series), and every nlohmann error is a FormatError naming the file.
void TestPipelineBasics::qualityFileOfAnotherShapeRefused() {
  const std::filesystem::path file = "/seq/processed/object_pose_solver/quality.json";
  const auto j = [](const char* text) { return nlohmann::json::parse(text); };
  QCOMPARE(pipeline::QualityTable::fromJson(j(R"({"stage": "s", "num_frames": 2, "tracks": {"A": {"m": [1, null]}}})"), file, 2).get("A", "m", 0),
           std::optional<double>(1.0));
  for (const char* text : {R"({"stage": "s", "num_frames": 2147483647, "tracks": {"A": {"m": []}}})",  // 32 GiB per series
                           R"({"stage": "s", "num_frames": 4294967298, "tracks": {"A": {"m": [1, 2]}}})",  // 2 as int
                           R"({"stage": "s", "num_frames": -1, "tracks": {}})", R"({"stage": 5, "num_frames": 2, "tracks": {}})",
                           R"({"stage": "s", "num_frames": 2, "tracks": {"A": {"m": "x"}}})",
                           R"({"stage": "s", "num_frames": 2, "tracks": {"A": {"m": ["x", 1]}}})",
                           R"({"stage": "s", "num_frames": 2, "tracks": {"A": {"m": [1, 2]}}, "units": {"m": 3}})", "[]"}) {
    try {
      pipeline::QualityTable::fromJson(j(text), file);
      QFAIL(text);
    } catch (const io::FormatError& e) {
      QCOMPARE(e.file(), file);
    }
  }
  // Known length: a stale file of another length is refused, not read past its end by a merge.
  QVERIFY_THROWS_EXCEPTION(io::FormatError, pipeline::QualityTable::fromJson(j(R"({"stage": "s", "num_frames": 2, "tracks": {}})"), file, 10));
}

void TestPipelineBasics::outputsBackUpWhatTheyReplace() {
  test::TempDir dir("outputs");
  const auto processed = dir.path() / "processed";
  const auto file = processed / "object_pose_solver" / "poses_o.npy";
  pipeline::StageOutputs first;
  first.add(file, std::string("first"));
  QVERIFY(!std::filesystem::exists(file));  // nothing is written before commit
  QVERIFY(first.commit(processed, "object-track").empty());
  pipeline::StageOutputs second;
  second.add(file, std::string("second"));
  const auto backup = second.commit(processed, "object-track");
  QVERIFY(!backup.empty());
  QCOMPARE(QString::fromStdString(test::readText(file)), QStringLiteral("second"));
  QCOMPARE(QString::fromStdString(test::readText(backup / "object_pose_solver" / "poses_o.npy")), QStringLiteral("first"));
  QVERIFY(backup.string().find("processed/backup/object-track/") != std::string::npos);
}

void TestPipelineBasics::stageLists() {
  const auto all = pipeline::parseStageList("all");
  QVERIFY(all.size() >= 3);
  QCOMPARE(pipeline::parseStageList("object-track,segment"), (std::vector<std::string>{"segment", "object-track"}));
  QVERIFY_THROWS_EXCEPTION(std::invalid_argument, pipeline::parseStageList("segment,teleport"));
}

QTEST_GUILESS_MAIN(TestPipelineBasics)
#include "test_pipeline_basics.moc"
