// hocap qa over a small dataset made of issue 26's plain recording (60 frames, every stage run):
// the clean recording, a copy whose first object jitters over frames 20..27, a copy with a
// truncated label file, and a copy in a dataset whose rig has one camera turned 2 degrees. (The 30-frame fixtures move objects 100 mm a frame in jerks: their
// ground truth itself goes back and forth.) The faults
// are found with the right kind, track and frames, the faulty recordings rank above the clean
// one, and the truncated file makes the scan exit 2 without stopping it.
#include <QtTest>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "io/annotation_files.h"
#include "io/layout_paths.h"
#include "io/npy.h"
#include "io/pose_tracks.h"
#include "io/sequence.h"
#include "test_support.h"

using namespace hocap;
namespace fs = std::filesystem;

class TestQaCommand : public QObject {
  Q_OBJECT
 private slots:
  void plantedFaultsRankAboveTheCleanRecording();
  void noRecordingExits2();
};

namespace {

const nlohmann::json* recordingEnding(const nlohmann::json& qa, const std::string& tail) {
  for (const auto& r : qa["recordings"])
    if (r["path"].get<std::string>().ends_with(tail)) return &r;
  return nullptr;
}

}  // namespace

void TestQaCommand::plantedFaultsRankAboveTheCleanRecording() {
  test::TempDir dir("qa-dataset");
  const fs::path root = dir.path() / "ds";
  test::copyTree(fs::path(HOCAP_TEST_DATA) / "hard_none", root);
  const fs::path clean = test::sequenceIn(root);
  const fs::path jittered = clean.string() + "_jitter", truncated = clean.string() + "_truncated";
  fs::copy(clean, jittered, fs::copy_options::recursive);
  fs::copy(clean, truncated, fs::copy_options::recursive);

  const auto load = io::loadSequence(jittered);
  QVERIFY(load.sequence);
  const int K = static_cast<int>(load.sequence->objects.size()), N = load.sequence->numFrames();
  QVERIFY(test::jitterObjectPoses(jittered / io::paths::kJointObjectPoses, K, N, 20, 28, 0.004));

  const std::string serial = load.sequence->realsense.front().serial;
  const fs::path label = truncated / serial / "label_000010.npz";
  QVERIFY(fs::exists(label));
  fs::resize_file(label, fs::file_size(label) / 2);

  // A second dataset whose rig has one camera turned by 2 degrees after calibration.
  const fs::path bumpedRoot = dir.path() / "ds2";
  test::copyTree(fs::path(HOCAP_TEST_DATA) / "hard_none", bumpedRoot);
  const fs::path bumped = test::sequenceIn(bumpedRoot);
  const std::string turned = load.sequence->realsense[1].serial;
  test::turnCamera(bumpedRoot, turned, 2);

  const auto r = test::runCli({"qa", test::qs(root), test::qs(bumpedRoot), "--json", "--threads", "2"});
  QVERIFY2(r.exitCode == 2, qPrintable(r.err));  // the truncated file
  const auto qa = nlohmann::json::parse(r.out.toStdString());
  QCOMPARE(qa["recordings"].size(), std::size_t{4});
  const auto* b = &qa["recordings"][0];
  for (const auto& rec : qa["recordings"])
    if (fs::path(rec["path"].get<std::string>()) == bumped) b = &rec;
  QCOMPARE(fs::path(b->at("path").get<std::string>()), bumped);
  QCOMPARE(b->at("findings")[0]["kind"].get<std::string>(), std::string("calibration"));
  QCOMPARE(b->at("findings")[0]["serial"].get<std::string>(), turned);
  const auto* j = recordingEnding(qa, "_jitter");
  const auto* t = recordingEnding(qa, "_truncated");
  const auto* c = &qa["recordings"].back();
  QVERIFY(j && t);
  QCOMPARE(fs::path(c->at("path").get<std::string>()), clean);  // the clean one ranks last
  QVERIFY(j->at("score").get<double>() > c->at("score").get<double>());
  QVERIFY(t->at("score").get<double>() > c->at("score").get<double>());
  QVERIFY(b->at("score").get<double>() > c->at("score").get<double>());

  const auto& top = j->at("findings")[0];
  QCOMPARE(top["kind"].get<std::string>(), std::string("jitter"));
  QCOMPARE(top["track"].get<std::string>(), load.sequence->objects[0].id);
  QVERIFY2(top["frames"][0].get<int>() < 28 && top["frames"][1].get<int>() > 20, top.dump().c_str());

  bool fileFound = false;
  for (const auto& f : t->at("findings"))
    if (f["kind"] == "file" && f.value("serial", "") == serial && f["detail"].get<std::string>().find("label_000010.npz") != std::string::npos) fileFound = true;
  QVERIFY2(fileFound, t->dump(1).c_str());
  qInfo("clean recording: %zu findings (score %.1f)", c->at("findings").size(), c->at("score").get<double>());
}

void TestQaCommand::noRecordingExits2() {
  test::TempDir dir("qa-empty");
  const auto r = test::runCli({"qa", test::qs(dir.path())});
  QCOMPARE(r.exitCode, 2);
  QVERIFY2(r.err.contains("no recording"), qPrintable(r.err));
}

QTEST_APPLESS_MAIN(TestQaCommand)
#include "test_qa_command.moc"
