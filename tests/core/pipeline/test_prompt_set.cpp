// PromptSet: the contracts' prompts.json read and written back, clicks added, moved and
// removed, absent ranges merged and cut.
#include <QElapsedTimer>
#include <QtTest>

#include "io/format_error.h"
#include "pipeline/prompt_set.h"
#include "test_support.h"

using namespace hocap;
namespace fs = std::filesystem;

class TestPromptSet : public QObject {
  Q_OBJECT
 private slots:
  void readsTheContractShapeAndWritesItBack();
  void clicksAreAddedMovedAndRemoved();
  void absentRangesMergeAndCut();
  void malformedFileNamesItself();
  void hostileFileNamesItself_data();
  void hostileFileNamesItself();
  void hugeAbsentRangeCostsNothing();
};

void TestPromptSet::readsTheContractShapeAndWritesItBack() {
  test::TempDir dir("prompt-set");
  const fs::path file = dir.path() / "prompts.json";
  test::writeText(file, R"({"objects": {"G01_1": [{"serial": "105322251564", "frame": 0, "points": [[320.5, 240, 1], [300, 200, 0]]}]}})");
  auto s = pipeline::PromptSet::read(file);
  QCOMPARE(s.pointCount(), 2);
  const auto* e = s.entry("G01_1", "105322251564", 0);
  QVERIFY(e);
  QCOMPARE(e->points[0].u, 320.5);
  QVERIFY(e->points[0].positive);
  QVERIFY(!e->points[1].positive);
  s.markAbsent("G01_1", {40, 50});
  s.write(file);
  const auto back = pipeline::PromptSet::read(file);
  QVERIFY(back == s);
  // The contract's reader keys stay as they were: objects/<id>/[serial, frame, points].
  const auto j = nlohmann::json::parse(test::readText(file));
  QCOMPARE(j["objects"]["G01_1"][0]["points"][1][2].get<int>(), 0);
  QCOMPARE(j["absent"]["G01_1"][0][1].get<int>(), 50);
  QVERIFY(pipeline::PromptSet::read(dir.path() / "none.json").pointCount() == 0);
}

void TestPromptSet::clicksAreAddedMovedAndRemoved() {
  pipeline::PromptSet s;
  s.addPoint("A", "cam1", 0, {10, 10, true});
  s.addPoint("A", "cam1", 0, {50, 50, true});
  s.addPoint("B", "cam1", 0, {100, 100, false});
  const auto near = s.pointNear("cam1", 0, 52, 49, 8);
  QVERIFY(near);
  QCOMPARE(near->first, std::string("A"));
  QCOMPARE(near->second, 1);
  QVERIFY(!s.pointNear("cam1", 0, 200, 200, 8));
  QVERIFY(!s.pointNear("cam1", 1, 52, 49, 8));  // another frame
  s.movePoint("A", "cam1", 0, 1, 60, 61);
  QCOMPARE(s.entry("A", "cam1", 0)->points[1].v, 61.0);
  s.removePoint("B", "cam1", 0, 0);
  QCOMPARE(s.objects(), std::vector<std::string>{"A"});
  QVERIFY(!s.entry("B", "cam1", 0));
}

void TestPromptSet::absentRangesMergeAndCut() {
  pipeline::PromptSet s;
  s.markAbsent("A", {10, 20});
  s.markAbsent("A", {20, 25});  // touching: one range
  s.markAbsent("A", {40, 45});
  QCOMPARE(s.absent("A").size(), std::size_t(2));
  QCOMPARE(s.absent("A")[0], (pipeline::FrameRange{10, 25}));
  s.markAbsent("A", {12, 14}, true);
  QCOMPARE(s.absent("A").size(), std::size_t(3));
  QVERIFY(s.isAbsent("A", 11) && !s.isAbsent("A", 12) && !s.isAbsent("A", 13) && s.isAbsent("A", 14));
  QVERIFY(!s.isAbsent("A", 25) && !s.isAbsent("B", 11));
  s.markAbsent("A", {0, 100}, true);
  QVERIFY(s.absent("A").empty());
}

void TestPromptSet::malformedFileNamesItself() {
  test::TempDir dir("prompt-set-bad");
  const fs::path file = dir.path() / "prompts.json";
  for (const char* text : {"{ not json", R"({"objects": []})", R"({"objects": {"A": [{"serial": "x", "points": [[1]]}]}})",
                           R"({"objects": {}, "absent": {"A": [[5, 2]]}})"}) {
    test::writeText(file, text);
    try {
      pipeline::PromptSet::read(file);
      QFAIL(text);
    } catch (const io::FormatError& e) {
      QVERIFY2(QString(e.what()).contains(test::qs(file)), e.what());
    }
  }
}

void TestPromptSet::hostileFileNamesItself_data() {
  QTest::addColumn<QString>("text");
  QTest::addColumn<QString>("words");
  const QString entry = R"({"objects": {"%1": [{"serial": "%2", "frame": %3, "points": [[%4, 1]]}]}})";
  QTest::newRow("frame 2^32+5 (5 as int)") << entry.arg("G01_1", "105322251564", "4294967301", "1") << "frame";
  QTest::newRow("frame past the recording") << entry.arg("G01_1", "105322251564", "10", "1") << "frame 10 is outside 0..9";
  QTest::newRow("serial ../../etc") << entry.arg("G01_1", "../../etc", "0", "1") << "'../../etc' holds a path separator";
  QTest::newRow("object id ..") << entry.arg("..", "105322251564", "0", "1") << "names a folder";
  QTest::newRow("point 1e400") << entry.arg("G01_1", "105322251564", "0", "1e400") << "1e400";
  QTest::newRow("point as text") << entry.arg("G01_1", "105322251564", "0", "\"u\"") << "a point is not";
  QTest::newRow("absent end 2^32+1") << R"({"objects": {}, "absent": {"A": [[0, 4294967297]]}})" << "absent.A[0][1]";
  QTest::newRow("absent past the recording") << R"({"objects": {}, "absent": {"A": [[0, 11]]}})" << "frame 11 is outside 0..10";
  QTest::newRow("absent not a list") << R"({"objects": {}, "absent": {"A": 5}})" << "absent.A";
  QTest::newRow("absent id with a slash") << R"({"objects": {}, "absent": {"a/b": [[0, 1]]}})" << "holds a path separator";
  QTest::newRow("deep nesting") << R"({"objects": {"A": )" + QString(100000, '[') + QString(100000, ']') + "}}" << "nests deeper";
}

// Read as Studio and the segment stage read it, with the recording's 10 frames known.
void TestPromptSet::hostileFileNamesItself() {
  QFETCH(QString, text);
  QFETCH(QString, words);
  test::TempDir dir("prompt-set-hostile");
  const fs::path file = dir.path() / "prompts.json";
  test::writeText(file, text.toStdString());
  try {
    pipeline::PromptSet::read(file, 10);
    QFAIL(qPrintable("accepted: " + text.left(100)));
  } catch (const io::FormatError& e) {
    QCOMPARE(e.file(), file);
    QVERIFY2(QString(e.what()).contains(words), e.what());
  }
}

// An absent range [0, 2^31 - 1) was a flag per frame: 2 GiB and two billion steps. Ranges are
// intervals now; merging and cutting keep working on them.
void TestPromptSet::hugeAbsentRangeCostsNothing() {
  test::TempDir dir("prompt-set-huge");
  const fs::path file = dir.path() / "prompts.json";
  test::writeText(file, R"({"objects": {}, "absent": {"A": [[0, 2147483647], [5, 2147483646], [2147483646, 2147483647]]}})");
  QElapsedTimer clock;
  clock.start();
  auto s = pipeline::PromptSet::read(file);
  QCOMPARE(s.absent("A"), (std::vector<pipeline::FrameRange>{{0, 2147483647}}));
  s.markAbsent("A", {100, 2147483000}, true);
  QCOMPARE(s.absent("A"), (std::vector<pipeline::FrameRange>{{0, 100}, {2147483000, 2147483647}}));
  s.markAbsent("A", {100, 200});  // touching the first: merged
  s.markAbsent("A", {300, 400});
  QCOMPARE(s.absent("A"), (std::vector<pipeline::FrameRange>{{0, 200}, {300, 400}, {2147483000, 2147483647}}));
  s.markAbsent("A", {150, 2147483100});  // over all three
  QCOMPARE(s.absent("A"), (std::vector<pipeline::FrameRange>{{0, 2147483647}}));
  QVERIFY2(clock.elapsed() < 1000, qPrintable(QString::number(clock.elapsed()) + " ms"));
  // With the recording's length known, such a range is refused outright.
  QVERIFY_THROWS_EXCEPTION(io::FormatError, pipeline::PromptSet::read(file, 300));
}

QTEST_APPLESS_MAIN(TestPromptSet)
#include "test_prompt_set.moc"
