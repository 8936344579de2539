// Atomic writes: the target holds the old or the new content, never a part; no litter.
#include <QtTest>

#include "io/atomic_write.h"
#include "io/format_error.h"
#include "test_support.h"

using namespace hocap;

class TestAtomicWrite : public QObject {
  Q_OBJECT
 private slots:
  void writesAndReplaces();
  void failureKeepsOldFile();
  void createsParentFolders();
};

static int entriesIn(const std::filesystem::path& dir) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++n;
  return n;
}

void TestAtomicWrite::writesAndReplaces() {
  test::TempDir dir("atomic");
  const auto path = dir.path() / "run.json";
  io::writeFileAtomic(path, std::string_view("first"));
  io::writeFileAtomic(path, std::string_view("second, longer"));
  QCOMPARE(QString::fromStdString(test::readText(path)), QStringLiteral("second, longer"));
  QCOMPARE(entriesIn(dir.path()), 1);  // no temporary left behind
}

void TestAtomicWrite::failureKeepsOldFile() {
  test::TempDir dir("atomic-fail");
  const auto path = dir.path() / "poses_o.npy";
  io::writeFileAtomic(path, std::string_view("precious"));
  // A folder in the way of the rename makes the write fail after the temporary was written.
  const auto blocked = dir.path() / "blocked";
  std::filesystem::create_directories(blocked / "child");
  QVERIFY_THROWS_EXCEPTION(io::FormatError, io::writeFileAtomic(blocked, std::string_view("x")));
  QCOMPARE(QString::fromStdString(test::readText(path)), QStringLiteral("precious"));
  QCOMPARE(entriesIn(dir.path()), 2);  // the file and the folder; the temporary is cleaned up
}

void TestAtomicWrite::createsParentFolders() {
  test::TempDir dir("atomic-dirs");
  const auto path = dir.path() / "processed" / "object_pose_solver" / "quality.json";
  io::writeFileAtomic(path, std::string_view("{}"));
  QVERIFY(std::filesystem::exists(path));
}

QTEST_GUILESS_MAIN(TestAtomicWrite)
#include "test_atomic_write.moc"
