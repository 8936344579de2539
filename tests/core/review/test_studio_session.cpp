// StudioSession: every edit (prompts, constraints, masks, a stage's range re-run) is one undo
// step written to the contracts' files at once; undo and redo put the files back exactly, also
// after the session is closed and opened again; broken files are set aside, never lost.
#include <QtTest>
#include <opencv2/imgcodecs.hpp>

#include "io/image_io.h"
#include "io/sequence.h"
#include "review/studio_session.h"
#include "test_support.h"

using namespace hocap;
namespace fs = std::filesystem;

class TestStudioSession : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void promptEditsUndoAndRedo();
  void constraintsAndMasksAreUndoable();
  void aStageRunIsOneStep();
  void historySurvivesReopening();
  void brokenFilesAreSetAside();
  void hostileFilesAreRefused();
  void aStageRecordCannotNameFilesOutside();

 private:
  std::optional<io::Sequence> seq_;
};

void TestStudioSession::initTestCase() {
  auto load = io::loadSequence(test::sequenceIn(fs::path(HOCAP_TEST_DATA) / "synth_a"));
  QVERIFY(load.sequence);
  seq_ = std::move(*load.sequence);
}

void TestStudioSession::promptEditsUndoAndRedo() {
  test::TempDir dir("session-prompts");
  review::StudioSession s(*seq_, dir.path());
  const fs::path file = dir.path() / "processed/studio/prompts.json";
  const std::string serial = seq_->realsense[0].serial, id = seq_->objects[0].id;
  s.editPrompts("click", [&](pipeline::PromptSet& p) { p.addPoint(id, serial, 0, {100, 120, true}); });
  QVERIFY(fs::exists(file));
  s.editPrompts("click", [&](pipeline::PromptSet& p) { p.addPoint(id, serial, 0, {130, 125, true}); });
  const std::string two = test::readText(file);
  QCOMPARE(s.prompts().pointCount(), 2);
  QCOMPARE(QString::fromStdString(s.undoText()), QString("click"));
  s.undo();
  QCOMPARE(s.prompts().pointCount(), 1);
  s.undo();
  QVERIFY(!fs::exists(file));  // before the first click there was no file
  QCOMPARE(s.prompts().pointCount(), 0);
  QVERIFY(!s.canUndo() && s.canRedo());
  s.redo();
  s.redo();
  QCOMPARE(test::readText(file), two);
  // A new edit after an undo drops the redo step.
  s.undo();
  s.editPrompts("negative", [&](pipeline::PromptSet& p) { p.addPoint(id, serial, 0, {10, 10, false}); });
  QVERIFY(!s.canRedo());
  QVERIFY(!s.prompts().entry(id, serial, 0)->points[1].positive);
  // An edit that changes nothing is no step.
  const int steps = s.history().size();
  s.editPrompts("nothing", [](pipeline::PromptSet&) {});
  QCOMPARE(s.history().size(), steps);
}

void TestStudioSession::constraintsAndMasksAreUndoable() {
  test::TempDir dir("session-fixes");
  review::StudioSession s(*seq_, dir.path());
  s.editConstraints("hold pose", [&](pipeline::Constraints& c) {
    pipeline::HeldObjectPose h;
    h.frame = 3;
    h.world_from_object.translation() = Eigen::Vector3d(0.1, 0.2, 0.3);
    c.objects[seq_->objects[0].id].push_back(h);
  });
  s.editConstraints("swap", [&](pipeline::Constraints& c) { c.swap_hands.push_back({5, 9}); });
  QCOMPARE(pipeline::readConstraints(dir.path() / pipeline::kConstraintsFile).swap_hands.size(), std::size_t(1));
  s.undo();
  QVERIFY(s.constraints().swap_hands.empty());
  QCOMPARE(s.constraints().objects.at(seq_->objects[0].id).front().frame, 3);

  const fs::path mask = dir.path() / "processed/segmentation/studio" / seq_->realsense[0].serial / "mask/mask_000000.png";
  cv::Mat first(48, 64, CV_8U, cv::Scalar(0));
  first(cv::Rect(10, 10, 20, 20)) = 1;
  s.editMask("paint", mask, first);
  cv::Mat second = first.clone();
  second(cv::Rect(30, 10, 10, 10)) = 2;
  s.editMask("paint", mask, second);
  s.undo();
  QCOMPARE(cv::countNonZero(io::readMaskImage(mask) != first), 0);
  s.undo();
  QVERIFY(!fs::exists(mask));
  s.redo();
  s.redo();
  QCOMPARE(cv::countNonZero(io::readMaskImage(mask) != second), 0);
}

void TestStudioSession::aStageRunIsOneStep() {
  test::TempDir dir("session-run");
  review::StudioSession s(*seq_, dir.path());
  // A stage's last run as the runner leaves it: its outputs listed in run.json.
  const fs::path folder = dir.path() / "processed/object_pose_solver";
  const fs::path poses = folder / "poses_o.npy";
  auto record = [&](const std::string& content) {
    test::writeText(poses, content);
    test::writeText(folder / "run.json", nlohmann::json{{"outputs", {poses.string(), (folder / "run.json").string()}}}.dump());
  };
  record("old results");
  const int token = s.beginStageRun({"object-track"}, "re-run object-track 30:38");
  record("new results");
  s.finishStageRun(token, {"object-track"}, true);
  QCOMPARE(QString::fromStdString(s.undoText()), QString("re-run object-track 30:38"));
  s.undo();
  QCOMPARE(test::readText(poses), std::string("old results"));
  s.redo();
  QCOMPARE(test::readText(poses), std::string("new results"));
  // A failed or cancelled run leaves no step.
  const int steps = s.history().size();
  const int failed = s.beginStageRun({"object-track"}, "cancelled");
  s.finishStageRun(failed, {"object-track"}, false);
  QCOMPARE(s.history().size(), steps);
  QCOMPARE(QString::fromStdString(s.undoText()), QString("re-run object-track 30:38"));
}

void TestStudioSession::historySurvivesReopening() {
  test::TempDir dir("session-reopen");
  const std::string serial = seq_->realsense[1].serial, id = seq_->objects[0].id;
  {
    review::StudioSession s(*seq_, dir.path());
    s.editPrompts("click 1", [&](pipeline::PromptSet& p) { p.addPoint(id, serial, 0, {1, 2, true}); });
    s.editPrompts("click 2", [&](pipeline::PromptSet& p) { p.addPoint(id, serial, 0, {3, 4, true}); });
    s.state()["frame"] = 17;
    s.autosave();
  }
  review::StudioSession s(*seq_, dir.path());
  QVERIFY(s.problems().empty());
  QCOMPARE(s.prompts().pointCount(), 2);
  QCOMPARE(s.state().value("frame", -1), 17);
  QCOMPARE(QString::fromStdString(s.undoText()), QString("click 2"));
  s.undo();
  QCOMPARE(s.prompts().pointCount(), 1);
}

void TestStudioSession::brokenFilesAreSetAside() {
  test::TempDir dir("session-broken");
  const fs::path file = dir.path() / "processed/studio/prompts.json";
  test::writeText(file, "{ broken");
  test::writeText(dir.path() / "processed/studio/history/history.json", "[1, 2");
  review::StudioSession s(*seq_, dir.path());
  QCOMPARE(s.problems().size(), std::size_t(2));
  QVERIFY2(QString::fromStdString(s.problems()[0] + s.problems()[1]).contains(test::qs(file)), s.problems()[0].c_str());
  QCOMPARE(s.prompts().pointCount(), 0);
  QCOMPARE(test::readText(file), std::string("{ broken"));  // untouched until an edit
  s.editPrompts("click", [&](pipeline::PromptSet& p) { p.addPoint(seq_->objects[0].id, seq_->realsense[0].serial, 0, {5, 5, true}); });
  QCOMPARE(test::readText(fs::path(file.string() + ".bad")), std::string("{ broken"));
  QCOMPARE(pipeline::PromptSet::read(file).pointCount(), 1);
  QVERIFY(fs::exists(dir.path() / "processed/studio/history/history.json.bad"));
}

// Files someone else wrote: each bad one is a listed problem and the session stays usable.
void TestStudioSession::hostileFilesAreRefused() {
  test::TempDir dir("session-hostile");
  const fs::path studio = dir.path() / "processed/studio";
  // The window reads "object" with value("object", 0): a text there threw in a slot.
  test::writeText(studio / "session.json", R"({"object": "two", "frame": 4294967297, "hand": 1, "mode": 3})");
  // A click on a frame the recording does not have, and an object id that is a path.
  test::writeText(studio / "prompts.json", R"({"objects": {"A": [{"serial": "x", "frame": 4294967296, "points": [[1, 2, 1]]}]}})");
  test::writeText(studio / "constraints.json", R"({"objects": {"../../x": [{"frame": 1, "world_from_object": [0, 0, 0, 1, 0, 0, 0]}]}})");
  {
    review::StudioSession s(*seq_, dir.path());
    QCOMPARE(s.state().value("object", 0), 0);  // dropped, not thrown
    QCOMPARE(s.state().value("frame", 0), 0);   // 2^32 + 1 is not frame 1
    QCOMPARE(s.state().value("hand", 0), 1);    // a good key stays
    QVERIFY(!s.state().contains("mode"));
    const QString all = QString::fromStdString([&] {
      std::string t;
      for (const auto& p : s.problems()) t += p + "\n";
      return t;
    }());
    QVERIFY2(all.contains("session.json") && all.contains("prompts.json") && all.contains("constraints.json"), qPrintable(all));
    QCOMPARE(s.prompts().pointCount(), 0);
    QVERIFY(s.constraints().empty());
  }
  // 100,000 nested brackets: the autosave's dump() recursed once per level and overflowed the stack.
  test::writeText(studio / "session.json", R"({"x": )" + std::string(100000, '[') + std::string(100000, ']') + "}");
  review::StudioSession s(*seq_, dir.path());
  QVERIFY(s.state().is_object() && !s.state().contains("x"));
  s.autosave();
  QVERIFY(test::readText(studio / "session.json").size() < 100);
  // An undo history whose position 2^32 + 1 was read as 1.
  test::writeText(studio / "history/history.json",
                  R"({"position": 4294967297, "next_id": 2, "edits": [{"id": 1, "description": "d", "files": []}]})");
  review::StudioSession h(*seq_, dir.path());
  QVERIFY(!h.canUndo());
  QVERIFY(fs::exists(studio / "history/history.json.bad"));
}

// A stage's run.json lists its outputs, and a range run's undo step captures them: one naming
// a file outside the recording must not make undo write or remove that file.
void TestStudioSession::aStageRecordCannotNameFilesOutside() {
  test::TempDir dir("session-outside");
  const fs::path rec = dir.path() / "rec", outside = dir.path() / "outside.txt";
  review::StudioSession s(*seq_, rec);
  const fs::path folder = rec / "processed/object_pose_solver";
  test::writeText(outside, "precious");
  test::writeText(folder / "poses_o.npy", "old");
  test::writeText(folder / "run.json", nlohmann::json{{"outputs", {(folder / "poses_o.npy").string(), outside.string(), "../../outside.txt",
                                                                   "/etc/passwd"}}}
                                           .dump());
  const int token = s.beginStageRun({"object-track"}, "re-run");
  test::writeText(folder / "poses_o.npy", "new");
  test::writeText(outside, "changed by the user since");
  s.finishStageRun(token, {"object-track"}, true);
  s.undo();
  QCOMPARE(test::readText(folder / "poses_o.npy"), std::string("old"));
  QCOMPARE(test::readText(outside), std::string("changed by the user since"));
}

QTEST_APPLESS_MAIN(TestStudioSession)
#include "test_studio_session.moc"
