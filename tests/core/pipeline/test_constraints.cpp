// constraints.json: what an annotator fixed survives a write and a read, a malformed file is an
// io::FormatError naming the file, a missing one is no constraints, and swap ranges are half-open.
#include <QtTest>
#include <nlohmann/json.hpp>

#include "io/format_error.h"
#include "pipeline/constraints.h"
#include "test_support.h"

using namespace hocap;

class TestConstraints : public QObject {
  Q_OBJECT
 private slots:
  void roundTrip();
  void missingFileIsNoConstraints();
  void malformedFileNamesTheFile();
  void hostileFileNamesTheFile_data();
  void hostileFileNamesTheFile();
  void framesPastTheRecordingRefused();
  void swapped();
};

void TestConstraints::roundTrip() {
  test::TempDir dir("constraints");
  pipeline::Constraints c;
  pipeline::HeldObjectPose o;
  o.frame = 12;
  o.world_from_object.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  o.world_from_object.translation() = Eigen::Vector3d(0.1, -0.2, 0.75);
  c.objects["G01_1"].push_back(o);
  c.hands["left"].push_back({40, 8, Eigen::Vector3d(0.01, 0.02, 0.5)});
  c.swap_hands.push_back({3, 9});
  const auto file = dir.path() / "processed/studio/constraints.json";
  pipeline::writeConstraints(file, c);
  const auto back = pipeline::readConstraints(file);
  QCOMPARE(back.objects.size(), std::size_t{1});
  const auto& bo = back.objects.at("G01_1").at(0);
  QCOMPARE(bo.frame, 12);
  QVERIFY(bo.world_from_object.isApprox(o.world_from_object, 1e-12));
  const auto& bh = back.hands.at("left").at(0);
  QCOMPARE(bh.frame, 40);
  QCOMPARE(bh.joint, 8);
  QCOMPARE(bh.world, Eigen::Vector3d(0.01, 0.02, 0.5));
  QCOMPARE(back.swap_hands.size(), std::size_t{1});
  QCOMPARE(back.swap_hands[0].begin, 3);
  QCOMPARE(back.swap_hands[0].end, 9);
  QVERIFY(!back.empty());
  // The documented layout, as the GUI and other tools write it by hand.
  const auto doc = nlohmann::json::parse(test::readText(file));
  QCOMPARE(doc["objects"]["G01_1"][0]["world_from_object"].size(), std::size_t{7});
  QVERIFY(doc["swap_hands"][0] == nlohmann::json({3, 9}));
}

void TestConstraints::missingFileIsNoConstraints() {
  QVERIFY(pipeline::readConstraints("/nonexistent/processed/studio/constraints.json").empty());
}

void TestConstraints::malformedFileNamesTheFile() {
  test::TempDir dir("constraints-bad");
  const auto file = dir.path() / "constraints.json";
  for (const char* text : {"{not json", "[]", R"({"objects": {"G01_1": [{"frame": 1, "world_from_object": [0, 0, 0, 1, 0, 0]}]}})",
                           R"({"objects": {"G01_1": [{"frame": -1, "world_from_object": [0, 0, 0, 1, 0, 0, 0]}]}})",
                           R"({"objects": {"G01_1": [{"frame": 1, "world_from_object": [0, 0, 0, 0, 0, 0, 0]}]}})",
                           R"({"hands": {"middle": []}})", R"({"hands": {"right": [{"frame": 2, "joint": 21, "world": [0, 0, 0]}]}})",
                           R"({"hands": {"right": [{"frame": 2, "joint": 3, "world": [0, "x", 0]}]}})", R"({"swap_hands": [[5, 5]]})",
                           R"({"swap_hands": [4]})"}) {
    test::writeText(file, text);
    try {
      pipeline::readConstraints(file);
      QFAIL(text);
    } catch (const io::FormatError& e) {
      QCOMPARE(e.file(), file);
      QVERIFY2(std::string(e.what()).find(file.string()) != std::string::npos, e.what());
    }
  }
}

// What nlohmann lets through unless asked: numbers that wrap around int, numbers out of range,
// names that would be path parts, nesting that overflows the stack in dump().
void TestConstraints::hostileFileNamesTheFile_data() {
  QTest::addColumn<QString>("text");
  QTest::addColumn<QString>("words");
  const QString pose = R"({"objects": {"%1": [{"frame": %2, "world_from_object": [0, 0, 0, 1, 0, 0, %3]}]}})";
  QTest::newRow("frame 2^32-1 (-1 as int)") << pose.arg("G01_1", "4294967295", "0") << "frame";
  QTest::newRow("frame 2^32+5 (5 as int)") << pose.arg("G01_1", "4294967301", "0") << "frame";
  QTest::newRow("frame 2^64") << pose.arg("G01_1", "18446744073709551616", "0") << "frame";
  QTest::newRow("translation 1e400") << pose.arg("G01_1", "3", "1e400") << "1e400";
  QTest::newRow("frame as text") << pose.arg("G01_1", "\"3\"", "0") << "frame";
  QTest::newRow("object id ../x") << pose.arg("../x", "3", "0") << "'../x' holds a path separator";
  QTest::newRow("object id ..") << pose.arg("..", "3", "0") << "names a folder";
  QTest::newRow("joint 2^32+3") << R"({"hands": {"right": [{"frame": 2, "joint": 4294967299, "world": [0, 0, 0]}]}})" << "joint";
  QTest::newRow("swap end 2^32+1") << R"({"swap_hands": [[0, 4294967297]]})" << "swap_hands[0][1]";
  QTest::newRow("swap begin negative wrap") << R"({"swap_hands": [[18446744073709551615, 4]]})" << "swap_hands[0][0]";
  QTest::newRow("deep nesting") << R"({"objects": {"G01_1": )" + QString(100000, '[') + QString(100000, ']') + "}}" << "nests deeper";
}

void TestConstraints::hostileFileNamesTheFile() {
  QFETCH(QString, text);
  QFETCH(QString, words);
  test::TempDir dir("constraints-hostile");
  const auto file = dir.path() / "constraints.json";
  test::writeText(file, text.toStdString());
  try {
    pipeline::readConstraints(file);
    QFAIL(qPrintable("accepted: " + text.left(100)));
  } catch (const io::FormatError& e) {
    QCOMPARE(e.file(), file);
    QVERIFY2(QString(e.what()).contains(words), e.what());
  }
}

// With the recording's length known, a fix on a frame it does not have is refused, as are swap
// ranges past its end.
void TestConstraints::framesPastTheRecordingRefused() {
  test::TempDir dir("constraints-frames");
  const auto file = dir.path() / "constraints.json";
  test::writeText(file, R"({"objects": {"G01_1": [{"frame": 9, "world_from_object": [0, 0, 0, 1, 0, 0, 0]}]}, "swap_hands": [[0, 10]]})");
  QCOMPARE(pipeline::readConstraints(file, 10).objects.at("G01_1").at(0).frame, 9);
  for (const char* text : {R"({"objects": {"G01_1": [{"frame": 10, "world_from_object": [0, 0, 0, 1, 0, 0, 0]}]}})",
                           R"({"hands": {"left": [{"frame": 12, "joint": 3, "world": [0, 0, 0]}]}})", R"({"swap_hands": [[0, 11]]})"}) {
    test::writeText(file, text);
    QVERIFY_THROWS_EXCEPTION(io::FormatError, pipeline::readConstraints(file, 10));
    QVERIFY(!pipeline::readConstraints(file).empty());  // without the length: not known to be wrong
  }
}

void TestConstraints::swapped() {
  pipeline::Constraints c;
  QVERIFY(!c.swapped(0));
  c.swap_hands = {{10, 15}};
  QVERIFY(!c.swapped(9));
  QVERIFY(c.swapped(10) && c.swapped(14));
  QVERIFY(!c.swapped(15));  // half-open, as --frames
  // A second swap over the same frames swaps them back.
  c.swap_hands.push_back({12, 20});
  QVERIFY(c.swapped(11) && !c.swapped(12) && !c.swapped(14) && c.swapped(15) && c.swapped(19) && !c.swapped(20));
}

QTEST_GUILESS_MAIN(TestConstraints)
#include "test_constraints.moc"
