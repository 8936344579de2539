// EditHistory on its own: steps undone and redone, and an undo history that came with a
// recording (history.json is a file someone else may have written) never makes undo or redo
// touch a file outside the recording's processed/ folder, whether it gets there by "..", an
// absolute path, a symbolic link or a history folder that is itself a link.
#include <QtTest>
#include <nlohmann/json.hpp>

#include "io/format_error.h"
#include "review/edit_history.h"
#include "test_support.h"

using namespace hocap;
namespace fs = std::filesystem;

class TestEditHistory : public QObject {
  Q_OBJECT
 private slots:
  void undoAndRedoPutFilesBack();
  void entryOutsideIsRefused_data();
  void entryOutsideIsRefused();
  void redoOutsideIsRefused();
  void badIdsAreRefused_data();
  void badIdsAreRefused();
  void historyFolderLinkedOutside();
  void missingCopyChangesNothing();
  void beginRefusesOutsideFiles();
  void labelsRunIsOneStep();
  void newEditAfterRefusal();
};

namespace {

// history.json with one step whose file did not exist before and exists after: undoing it
// removes the file, redoing it writes the step's copy.
void writeHistory(const fs::path& root, const std::string& path, int position, int id = 1, bool before = false) {
  const nlohmann::json j{{"position", position},
                         {"next_id", id + 1},
                         {"edits", {{{"id", id}, {"description", "crafted"}, {"files", {{{"path", path}, {"before", before}, {"after", true}}}}}}}};
  test::writeText(root / "processed/studio/history/history.json", j.dump(1));
}

}  // namespace

void TestEditHistory::undoAndRedoPutFilesBack() {
  test::TempDir dir("history-basic");
  const fs::path file = dir.path() / "processed/studio/prompts.json";
  test::writeText(file, "one");
  review::EditHistory h(dir.path());
  const int id = h.begin("edit", {"processed/studio/prompts.json"});
  test::writeText(file, "two");
  h.commit(id);
  QCOMPARE(h.undo().size(), std::size_t(1));
  QCOMPARE(test::readText(file), std::string("one"));
  h.redo();
  QCOMPARE(test::readText(file), std::string("two"));
  review::EditHistory again(dir.path());
  std::vector<std::string> problems;
  again.load(&problems);
  QVERIFY2(problems.empty(), problems.empty() ? "" : problems[0].c_str());
  QCOMPARE(again.undoText(), std::string("edit"));
  again.undo();
  QCOMPARE(test::readText(file), std::string("one"));
}

void TestEditHistory::entryOutsideIsRefused_data() {
  QTest::addColumn<QString>("how");
  QTest::newRow("dot-dot") << "dotdot";
  QTest::newRow("absolute") << "absolute";
  QTest::newRow("symlink") << "symlink";
  QTest::newRow("dot-dot inside processed") << "processed-dotdot";
}

// The recording is dir/a/rec; the file that must stay is dir/outside.txt.
void TestEditHistory::entryOutsideIsRefused() {
  QFETCH(QString, how);
  test::TempDir dir("history-outside");
  const fs::path root = dir.path() / "a/rec";
  const fs::path outside = dir.path() / "outside.txt";
  test::writeText(outside, "precious");
  std::string entry;
  if (how == "dotdot") entry = "../../outside.txt";
  else if (how == "absolute") entry = outside.string();
  else if (how == "processed-dotdot") entry = "processed/../../../outside.txt";
  else {
    fs::create_directories(root / "processed");
    fs::create_directory_symlink(dir.path(), root / "processed/link");
    entry = "processed/link/outside.txt";
  }
  writeHistory(root, entry, 1);

  review::EditHistory h(root);
  std::vector<std::string> problems;
  h.load(&problems);
  QCOMPARE(problems.size(), std::size_t(1));
  QVERIFY2(QString::fromStdString(problems[0]).contains("history.json"), problems[0].c_str());
  QVERIFY(h.canUndo());  // so that Undo says why instead of doing nothing silently
  try {
    h.undo();
    QFAIL("undo of a history naming a file outside the recording was not refused");
  } catch (const io::FormatError& e) {
    QCOMPARE(e.file().filename().string(), std::string("history.json"));
    QVERIFY2(QString(e.what()).contains("refused"), e.what());
  }
  QVERIFY(fs::exists(outside));
  QCOMPARE(test::readText(outside), std::string("precious"));
}

void TestEditHistory::redoOutsideIsRefused() {
  test::TempDir dir("history-redo");
  const fs::path root = dir.path() / "a/rec";
  const fs::path outside = dir.path() / "outside.txt";
  test::writeText(outside, "precious");
  writeHistory(root, "../../outside.txt", 0);
  // The step's copy (history/1/after/../../outside.txt), as if it held new content for it.
  fs::create_directories(root / "processed/studio/history/1/after");
  test::writeText(root / "processed/studio/history/outside.txt", "overwritten");
  review::EditHistory h(root);
  std::vector<std::string> problems;
  h.load(&problems);
  QCOMPARE(problems.size(), std::size_t(1));
  QVERIFY_THROWS_EXCEPTION(io::FormatError, h.redo());
  QCOMPARE(test::readText(outside), std::string("precious"));
}

void TestEditHistory::badIdsAreRefused_data() {
  QTest::addColumn<int>("id");
  QTest::newRow("zero") << 0;
  QTest::newRow("negative") << -3;
  QTest::newRow("huge") << 2'000'000'000;
}

void TestEditHistory::badIdsAreRefused() {
  QFETCH(int, id);
  test::TempDir dir("history-ids");
  const fs::path file = dir.path() / "processed/studio/prompts.json";
  test::writeText(file, "kept");
  writeHistory(dir.path(), "processed/studio/prompts.json", 1, id);
  review::EditHistory h(dir.path());
  std::vector<std::string> problems;
  h.load(&problems);
  QCOMPARE(problems.size(), std::size_t(1));
  QVERIFY2(QString::fromStdString(problems[0]).contains("id"), problems[0].c_str());
  QVERIFY_THROWS_EXCEPTION(io::FormatError, h.undo());
  QCOMPARE(test::readText(file), std::string("kept"));
}

// processed/studio/history itself a link out of the recording: nothing is written, renamed or
// removed there, and no new step is begun through it.
void TestEditHistory::historyFolderLinkedOutside() {
  test::TempDir dir("history-linked");
  const fs::path root = dir.path() / "rec", elsewhere = dir.path() / "elsewhere";
  test::writeText(elsewhere / "1/keep.txt", "precious");
  fs::create_directories(root / "processed/studio");
  fs::create_directory_symlink(elsewhere, root / "processed/studio/history");
  writeHistory(root, "processed/studio/prompts.json", 0, 1);
  const std::string history = test::readText(elsewhere / "history.json");
  test::writeText(root / "processed/studio/prompts.json", "prompts");
  review::EditHistory h(root);
  std::vector<std::string> problems;
  h.load(&problems);
  QCOMPARE(problems.size(), std::size_t(1));
  QVERIFY_THROWS_EXCEPTION(io::FormatError, h.begin("edit", {"processed/studio/prompts.json"}));
  QCOMPARE(test::readText(elsewhere / "history.json"), history);
  QCOMPARE(test::readText(elsewhere / "1/keep.txt"), std::string("precious"));
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::recursive_directory_iterator(elsewhere)) ++entries;
  QCOMPARE(entries, 3);  // history.json, 1/, 1/keep.txt
}

// A step claims a copy the history does not hold: undo changes nothing rather than restoring
// an empty file.
void TestEditHistory::missingCopyChangesNothing() {
  test::TempDir dir("history-missing");
  const fs::path file = dir.path() / "processed/studio/prompts.json";
  test::writeText(file, "current");
  writeHistory(dir.path(), "processed/studio/prompts.json", 1, 1, true);
  review::EditHistory h(dir.path());
  std::vector<std::string> problems;
  h.load(&problems);
  QVERIFY(problems.empty());
  QVERIFY_THROWS_EXCEPTION(io::FormatError, h.undo());
  QCOMPARE(test::readText(file), std::string("current"));
  QCOMPARE(h.position(), 1);
}

void TestEditHistory::beginRefusesOutsideFiles() {
  test::TempDir dir("history-begin");
  const fs::path root = dir.path() / "rec";
  test::writeText(dir.path() / "outside.txt", "precious");
  review::EditHistory h(root);
  QVERIFY_THROWS_EXCEPTION(io::FormatError, h.begin("edit", {"../outside.txt"}));
  QVERIFY_THROWS_EXCEPTION(io::FormatError, h.begin("edit", {dir.path() / "outside.txt"}));
  QVERIFY_THROWS_EXCEPTION(io::FormatError, h.begin("edit", {"processed/studio/history/history.json"}));
  QVERIFY(!fs::exists(h.folder()));  // nothing captured
  // A file that the edit made outside processed/ refuses the step as a whole.
  const int id = h.begin("edit", {"processed/a.txt"});
  QVERIFY_THROWS_EXCEPTION(io::FormatError, h.commit(id, {"../outside.txt"}));
  QCOMPARE(h.size(), 0);
  QVERIFY(!fs::exists(h.folder() / std::to_string(id)));
}

// A labels run writes the annotation files beside processed/: its step undoes them, and only
// names of that shape pass (a label name in a folder that is no camera's, or one level deeper,
// does not).
void TestEditHistory::labelsRunIsOneStep() {
  test::TempDir dir("history-labels");
  const fs::path label = dir.path() / "105322251564/label_000000.npz", poses = dir.path() / "poses_o.npy";
  test::writeText(label, "old label");
  review::EditHistory h(dir.path());
  const int id = h.begin("labels", {"105322251564/label_000000.npz", "poses_o.npy"});
  test::writeText(label, "new label");
  test::writeText(poses, "new poses");
  h.commit(id);
  h.undo();
  QCOMPARE(test::readText(label), std::string("old label"));
  QVERIFY(!fs::exists(poses));
  h.redo();
  QCOMPARE(test::readText(poses), std::string("new poses"));
  for (const char* bad : {"meta.yaml", "a/b/label_000000.npz", "../label_000000.npz", "cam/label_00000x.npz", "cam/poses_o.npy",
                          "processed.npy", "cam/label_000000.npz.tmp"})
    QVERIFY_THROWS_EXCEPTION(io::FormatError, h.begin("edit", {bad}));
}

void TestEditHistory::newEditAfterRefusal() {
  test::TempDir dir("history-after");
  writeHistory(dir.path(), "../outside.txt", 1);
  review::EditHistory h(dir.path());
  h.load();
  QVERIFY(fs::exists(h.folder() / "history.json.bad"));  // kept for whoever wants to look
  const fs::path file = dir.path() / "processed/studio/prompts.json";
  const int id = h.begin("edit", {"processed/studio/prompts.json"});
  test::writeText(file, "new");
  h.commit(id);
  QVERIFY(id >= 1);
  QCOMPARE(h.undoText(), std::string("edit"));
  h.undo();
  QVERIFY(!fs::exists(file));
  QVERIFY(!h.canUndo());
  QCOMPARE(h.undo().size(), std::size_t(0));  // the refusal was for the old history only
}

QTEST_GUILESS_MAIN(TestEditHistory)
#include "test_edit_history.moc"
