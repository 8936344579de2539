// File > Import ROS bag under Xvfb: the form drives the same core import as `hocap import-bag`,
// off the UI thread with progress; Cancel stops at a checkpoint, Import resumes; the summary
// table lists every stream; Open recording opens it in the review window.
#include <QLabel>
#include <QLineEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QSignalSpy>
#include <QTableWidget>
#include <QtTest>

#include "capture/rig_bag.h"
#include "import_bag_dialog.h"
#include "main_window.h"
#include "sync_offset_plot.h"
#include "test_support.h"

using namespace hocap;
namespace fs = std::filesystem;

class TestImportBagDialog : public QObject {
  Q_OBJECT
 private slots:
  void importCancelResumeAndOpen() {
    test::TempDir dir("gui_import_bag");
    capture::RigBagSpec spec;
    spec.bag = dir.path() / "rig.bag";
    spec.calibration = dir.path() / "calib";
    spec.seconds = 10.0;
    spec.width = 320, spec.height = 240, spec.pv_width = 320, spec.pv_height = 180;
    spec.dropped = {{2, 40}};
    capture::writeRigBag(spec);

    studio::MainWindow window(nullptr, false);
    window.resize(1600, 900);
    window.show();
    auto* dialog = window.showImportBag();
    QVERIFY(dialog->isVisible());
    dialog->setPaths(test::qs(spec.bag), test::qs(spec.calibration), test::qs(dir.path() / "data"));
    QSignalSpy finished(dialog, &studio::ImportBagDialog::importFinished);
    auto* progress = dialog->findChild<QProgressBar*>(QStringLiteral("progress"));
    auto* status = dialog->findChild<QLabel*>(QStringLiteral("status"));

    // Start, then cancel as soon as 5 frames are written (from the progress bar's own signal,
    // so the cancel lands with ~290 frames still to go): the UI stays responsive meanwhile.
    bool clicked = false;
    connect(progress, &QProgressBar::valueChanged, dialog, [&](int v) {
      if (clicked || v < 5 || !status->text().startsWith(QStringLiteral("Writing frames"))) return;
      clicked = true;
      QTest::mouseClick(dialog->findChild<QPushButton*>(QStringLiteral("cancel")), Qt::LeftButton);
    });
    QTest::mouseClick(dialog->findChild<QPushButton*>(QStringLiteral("import")), Qt::LeftButton);
    QVERIFY(dialog->running());
    QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, 60000);
    QVERIFY(clicked);
    QCOMPARE(finished.at(0).at(0).toBool(), false);
    QVERIFY2(status->text().contains(QStringLiteral("Import again to resume")), qPrintable(status->text()));
    const fs::path seq = finished.at(0).at(1).toString().toStdString();
    QVERIFY(!fs::exists(seq / "meta.yaml"));

    // Import again: it resumes and finishes; the table has the 17 streams, the lost frame in red.
    QTest::mouseClick(dialog->findChild<QPushButton*>(QStringLiteral("import")), Qt::LeftButton);
    QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 2, 120000);
    QVERIFY2(finished.at(1).at(0).toBool(), qPrintable(status->text()));
    QVERIFY(status->text().contains(QStringLiteral("299 frames")));
    QVERIFY(status->text().contains(QStringLiteral("resumed")));
    auto* table = dialog->findChild<QTableWidget*>(QStringLiteral("streams"));
    QCOMPARE(table->rowCount(), 17);
    int red = 0;
    for (int r = 0; r < table->rowCount(); ++r) {
      if (table->item(r, 4)->text() == QStringLiteral("0")) continue;
      ++red;
      QVERIFY(table->item(r, 0)->text().startsWith(QStringLiteral("/037522251142/")));  // the camera that lost a frame
    }
    QCOMPARE(red, 2);  // its colour and its depth
    auto* plot = dialog->findChild<views::SyncOffsetPlot*>(QStringLiteral("syncOffsetPlot"));
    QCOMPARE(plot->streamCount(), 17);
    QCOMPARE(plot->gapCount(), 0);  // the frame set with the gap was dropped
    const fs::path shots = fs::path(HOCAP_TEST_DATA) / "screens";
    fs::create_directories(shots);
    QVERIFY(dialog->grab().save(QString::fromStdString((shots / "import_bag.png").string())));

    // Open recording: the review window loads it.
    QSignalSpy opened(&window, &studio::MainWindow::sequenceOpened);
    QTest::mouseClick(dialog->findChild<QPushButton*>(QStringLiteral("open")), Qt::LeftButton);
    QTRY_COMPARE_WITH_TIMEOUT(opened.count(), 1, 60000);
    QCOMPARE(window.numFrames(), 299);

    // A bad bag: the error is shown in the dialog, nothing crashes.
    test::writeText(dir.path() / "bad.bag", "not a bag");
    dialog->setPaths(test::qs(dir.path() / "bad.bag"), test::qs(spec.calibration), test::qs(dir.path() / "data2"));
    dialog->startImport();
    QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 3, 60000);
    QVERIFY2(status->text().contains(QStringLiteral("Import failed")) && status->text().contains(QStringLiteral("bad.bag")), qPrintable(status->text()));
  }
};

QTEST_MAIN(TestImportBagDialog)
#include "test_import_bag_dialog.moc"
