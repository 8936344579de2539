// Atomic writes: the target holds the old or the new content, never a part; no litter.
#include <QtTest>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>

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
  void modeIsKept();
  void newFileHonoursUmask();
  void plantedLinkIsNotFollowed();
  void longNameFits();
  void viaTemporaryKeepsExtension();
  void viaTemporaryFailureKeepsOldFile();
  void viaTemporaryReplacedByLink();
};

static mode_t modeOf(const std::filesystem::path& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 ? (st.st_mode & 07777) : 0;
}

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

void TestAtomicWrite::modeIsKept() {
  test::TempDir dir("atomic-mode");
  const auto path = dir.path() / "private.json";
  io::writeFileAtomic(path, std::string_view("one"));
  QVERIFY(::chmod(path.c_str(), 0600) == 0);
  io::writeFileAtomic(path, std::string_view("two"));
  QCOMPARE(modeOf(path), mode_t(0600));
  QVERIFY(::chmod(path.c_str(), 0640) == 0);
  io::writeFileAtomic(path, std::string_view("three"), io::FileSync::Later);
  QCOMPARE(modeOf(path), mode_t(0640));
  QCOMPARE(test::readText(path), std::string("three"));
}

void TestAtomicWrite::newFileHonoursUmask() {
  test::TempDir dir("atomic-umask");
  const mode_t old = ::umask(077);
  io::writeFileAtomic(dir.path() / "a", std::string_view("x"));
  ::umask(022);
  io::writeFileAtomic(dir.path() / "b", std::string_view("x"));
  ::umask(old);
  QCOMPARE(modeOf(dir.path() / "a"), mode_t(0600));
  QCOMPARE(modeOf(dir.path() / "b"), mode_t(0644));
}

// Someone who may write in the folder plants links at the names the temporary used to get
// (pid and a counter): the write must neither follow one nor leave the target a link.
void TestAtomicWrite::plantedLinkIsNotFollowed() {
  test::TempDir dir("atomic-link");
  const auto path = dir.path() / "constraints.json";
  const auto victim = dir.path() / "victim.txt";
  test::writeText(victim, "precious");
  for (int i = 0; i < 500; ++i)
    std::filesystem::create_symlink(victim, dir.path() / (".constraints.json.tmp." + std::to_string(::getpid()) + "." + std::to_string(i)));
  io::writeFileAtomic(path, std::string_view("new"));
  QCOMPARE(test::readText(victim), std::string("precious"));
  QVERIFY(!std::filesystem::is_symlink(path));
  QCOMPARE(test::readText(path), std::string("new"));
}

void TestAtomicWrite::longNameFits() {
  test::TempDir dir("atomic-long");
  const auto path = dir.path() / (std::string(250, 'n') + ".npy");
  io::writeFileAtomic(path, std::string_view("x"));
  QCOMPARE(test::readText(path), std::string("x"));
  QCOMPARE(entriesIn(dir.path()), 1);
}

void TestAtomicWrite::viaTemporaryKeepsExtension() {
  test::TempDir dir("atomic-via");
  const auto path = dir.path() / "video.mp4";
  test::writeText(path, "old");
  QVERIFY(::chmod(path.c_str(), 0600) == 0);
  std::filesystem::path seen;
  io::writeViaTemporary(path, [&](const std::filesystem::path& tmp) {
    seen = tmp;
    QVERIFY(std::filesystem::exists(tmp));  // reserved before the library gets it
    std::ofstream(tmp, std::ios::trunc) << "new frames";
  });
  QCOMPARE(QString::fromStdString(seen.extension().string()), QStringLiteral(".mp4"));
  QCOMPARE(seen.parent_path(), path.parent_path());
  QCOMPARE(test::readText(path), std::string("new frames"));
  QCOMPARE(modeOf(path), mode_t(0600));
  QCOMPARE(entriesIn(dir.path()), 1);
}

void TestAtomicWrite::viaTemporaryFailureKeepsOldFile() {
  test::TempDir dir("atomic-via-fail");
  const auto path = dir.path() / "video.mp4";
  test::writeText(path, "old");
  QVERIFY_THROWS_EXCEPTION(std::runtime_error, io::writeViaTemporary(path, [](const std::filesystem::path& tmp) {
                             std::ofstream(tmp) << "half";
                             throw std::runtime_error("encoder died");
                           }));
  QCOMPARE(test::readText(path), std::string("old"));
  QCOMPARE(entriesIn(dir.path()), 1);
}

// The temporary swapped for a link while the library had it: not renamed into place.
void TestAtomicWrite::viaTemporaryReplacedByLink() {
  test::TempDir dir("atomic-via-link");
  const auto path = dir.path() / "video.mp4";
  const auto victim = dir.path() / "victim.txt";
  test::writeText(path, "old");
  test::writeText(victim, "precious");
  QVERIFY_THROWS_EXCEPTION(io::FormatError, io::writeViaTemporary(path, [&](const std::filesystem::path& tmp) {
                             std::filesystem::remove(tmp);
                             std::filesystem::create_symlink(victim, tmp);
                           }));
  QCOMPARE(test::readText(path), std::string("old"));
  QVERIFY(!std::filesystem::is_symlink(path));
  QCOMPARE(entriesIn(dir.path()), 2);
}

QTEST_GUILESS_MAIN(TestAtomicWrite)
#include "test_atomic_write.moc"
