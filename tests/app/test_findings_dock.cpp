// The quality scan in the review window, under Xvfb, on issue 28's released recording with left
// and right swapped over frames 40..50: the QA findings dock offers a scan, lists the swap, the
// timeline shows it as a "qa" strip, F goes to it; the next open of the unchanged recording
// lists the last scan without scanning; File > Scan dataset ranks the faulty recording above
// the clean one and a double-click opens it at its worst finding.
#include <QTableWidget>
#include <QtTest>
#include <filesystem>

#include "dataset_scan_dialog.h"
#include "findings_dock.h"
#include "io/npy.h"
#include "io/layout_paths.h"
#include "main_window.h"
#include "test_support.h"
#include "timeline.h"
#include "window_capture.h"

namespace fs = std::filesystem;
using namespace hocap;
using hocap::studio::MainWindow;

class TestFindingsDock : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void scanListsMarksAndJumps();
  void datasetScanRanksAndOpens();

 private:
  test::TempDir dir_{"qa-gui"};
  fs::path clean_, swapped_;
};

void TestFindingsDock::initTestCase() {
  const fs::path root = dir_.path() / "ds";
  test::copyTree(fs::path(HOCAP_TEST_DATA) / "qa_rel_21", root);
  clean_ = test::sequenceIn(root);
  swapped_ = clean_.string() + "_swap";
  fs::copy(clean_, swapped_, fs::copy_options::recursive);
  const fs::path file = swapped_ / io::paths::kPosesM;
  auto a = io::readNpy(file);
  auto m = a.values<float>();
  const std::size_t N = a.shape[1];
  for (std::size_t f = 40; f < 50; ++f)
    for (std::size_t i = 0; i < 51; ++i) std::swap(m[f * 51 + i], m[(N + f) * 51 + i]);
  io::writeNpy(file, io::NpyArray::from({2, N, 51}, std::span<const float>(m)));
}

void TestFindingsDock::scanListsMarksAndJumps() {
  MainWindow w(nullptr, false);
  w.resize(1600, 1000);
  w.show();
  w.openSequence(QString::fromStdString(swapped_.string()));
  QVERIFY(QTest::qWaitFor([&] { return w.currentFrame() == 0; }, 60000));
  auto* dock = w.findingsDock();
  QVERIFY(QTest::qWaitFor([&] { return dock->stateText().contains("Not scanned"); }, 10000));
  QSignalSpy finished(dock, &studio::FindingsDock::scanFinished);
  dock->scan();
  QVERIFY(dock->isScanning());
  QVERIFY(finished.wait(120000));
  QCOMPARE(finished.front().front().toBool(), true);
  bool swap = false;
  for (int r = 0; r < dock->table()->rowCount(); ++r)
    if (dock->table()->item(r, 0)->text() == "hand_swap" && dock->table()->item(r, 3)->text() == "40:50") swap = true;
  QVERIFY2(swap, qPrintable(dock->stateText()));
  QVERIFY(dock->isVisible());
  // The strips: a qa track red over 40..49, green elsewhere.
  const review::QualityTrack* strip = nullptr;
  for (const auto& t : w.timeline()->tracks().tracks)
    if (t.stage == "qa" && t.metric == "hand_swap" && t.subject == "right") strip = &t;
  QVERIFY(strip);
  QCOMPARE(*strip->badness(45), 1.0f);
  QCOMPARE(*strip->badness(10), 0.0f);
  // F walks the findings by their first frames; one of them starts at 40.
  w.activateWindow();
  QVERIFY(QTest::qWaitForWindowActive(&w));
  bool reached = false;
  for (int i = 0; i < dock->table()->rowCount() + 1 && !reached; ++i) {
    QTest::keyClick(&w, Qt::Key_F);
    QTest::qWait(50);
    reached = QTest::qWaitFor([&] { return w.currentFrame() == 40; }, 3000);
  }
  QVERIFY(reached);
  if (const QString shot = qEnvironmentVariable("HOCAP_QA_SCREENSHOT"); !shot.isEmpty()) studio::savePixmapAtomic(w.grab(), shot);

  // Opened again, unchanged: the last scan is listed as it was, without a scan.
  const int rows = dock->table()->rowCount();
  w.openSequence(QString::fromStdString(swapped_.string()));
  QVERIFY(QTest::qWaitFor([&] { return dock->stateText().contains("from the last scan"); }, 30000));
  QCOMPARE(dock->table()->rowCount(), rows);
}

void TestFindingsDock::datasetScanRanksAndOpens() {
  MainWindow w(nullptr, false);
  w.show();
  auto* dialog = w.showDatasetScan();
  dialog->setFolder(QString::fromStdString(clean_.parent_path().parent_path().string()));
  QSignalSpy finished(dialog, &studio::DatasetScanDialog::scanFinished);
  dialog->scan();
  QVERIFY(dialog->isScanning());
  QVERIFY(finished.wait(180000));
  QCOMPARE(finished.front().front().toBool(), true);
  QCOMPARE(dialog->table()->rowCount(), 2);
  QCOMPARE(fs::path(dialog->table()->item(0, 2)->text().toStdString()), swapped_);
  const int worst = dialog->result().recordings.front().findings.front().frames.begin;
  QVERIFY(dialog->table()->item(0, 4)->text().contains("frames"));
  // Double-click: the recording opens at its worst finding.
  emit dialog->table()->cellDoubleClicked(0, 2);
  QVERIFY(QTest::qWaitFor([&] { return w.isLoaded() && w.data()->sequence().folder == swapped_ && w.currentFrame() == worst; }, 60000));
}

QTEST_MAIN(TestFindingsDock)
#include "test_findings_dock.moc"
