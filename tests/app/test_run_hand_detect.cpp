// `hocap run --stages hand-detect --redetect`: MediaPipe Hands on every RealSense image of a
// frame range, written in HO-Cap's layout; the frames outside the range keep the earlier
// file's values, and that file goes to backup first.
#include <QtTest>

#include "io/npz.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace hocap;
using test::qs;

class TestRunHandDetect : public QObject {
  Q_OBJECT
 private slots:
  void redetectWritesTheRangeAndKeepsTheRest();
};

void TestRunHandDetect::redetectWritesTheRangeAndKeepsTheRest() {
  test::TempDir dir("run-hand-detect");
  const fs::path root = test::copyTree(fs::path(HOCAP_TEST_DATA) / "synth_a", dir.path() / "root");
  const fs::path seq = test::sequenceIn(root);
  const fs::path file = seq / "processed/hand_detection/mp_handmarks_results.npz";
  const auto before = io::readNpz(file);
  const auto r = test::runCli({"run", qs(seq), "--stages", "hand-detect", "--redetect", "--frames", "0:2", "--threads", "2"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
  const auto after = io::readNpz(file);
  QCOMPARE(after.keys(), before.keys());
  int detected = 0;
  for (const auto& key : before.keys()) {
    const auto& a = after.at(key);
    QCOMPARE(a.shape, (std::vector<std::size_t>{2, 30, 21, 2}));
    const auto va = a.values<std::int64_t>(), vb = before.at(key).values<std::int64_t>();
    for (int s = 0; s < 2; ++s)
      for (int f = 0; f < 30; ++f)
        for (int i = 0; i < 42; ++i) {
          const std::size_t at = ((static_cast<std::size_t>(s) * 30 + f) * 21) * 2 + static_cast<std::size_t>(i);
          if (f >= 2) QCOMPARE(va[at], vb[at]);  // outside the range: the earlier values
          else {
            QVERIFY(va[at] >= -1 && va[at] < 640);
            detected += va[at] >= 0;
          }
        }
  }
  qInfo("MediaPipe on the synthetic stand-in hands: %d joint coordinates found in frames 0-1 of 8 views", detected);
  // The imported file was moved to backup before being replaced.
  bool backedUp = false;
  for (const auto& e : fs::recursive_directory_iterator(seq / "processed/backup"))
    backedUp |= e.path().filename() == "mp_handmarks_results.npz";
  QVERIFY(backedUp);
}

QTEST_GUILESS_MAIN(TestRunHandDetect)
#include "test_run_hand_detect.moc"
