// The quality scan in the review window: the open recording's findings in a dock and as strips
// on the timeline (FindingsDock), F going to the next one, and File > Scan dataset over a folder
// (DatasetScanDialog), whose recordings open at their worst finding.
#include <QMenuBar>
#include <QStatusBar>

#include "camera_grid.h"
#include "dataset_scan_dialog.h"
#include "findings_dock.h"
#include "main_window.h"
#include "review/qa_marks.h"
#include "timeline.h"

namespace hocap::studio {

void MainWindow::buildQa() {
  findingsDock_ = new FindingsDock(this);
  addDockWidget(Qt::BottomDockWidgetArea, findingsDock_);
  findingsDock_->hide();
  QMenu* file = nullptr;
  QMenu* view = nullptr;
  QMenu* play = nullptr;
  for (auto* a : menuBar()->actions()) {
    if (a->text() == QStringLiteral("&File")) file = a->menu();
    if (a->text() == QStringLiteral("&View")) view = a->menu();
    if (a->text() == QStringLiteral("&Playback")) play = a->menu();
  }
  auto* scanAction = new QAction(QStringLiteral("&Scan dataset..."), this);
  scanAction->setShortcut(QKeySequence(QStringLiteral("Ctrl+Shift+D")));
  connect(scanAction, &QAction::triggered, this, [this] { showDatasetScan(); });
  if (file) file->insertAction(file->actions().value(3), scanAction);  // after Import ROS bag
  if (view) view->addAction(findingsDock_->toggleViewAction());
  if (play)
    play->addAction(QStringLiteral("Next QA finding"), QKeySequence(QStringLiteral("F")), this, [this] {
      if (!findingsDock_->isVisible()) findingsDock_->show();
      findingsDock_->next(shown_ >= 0 ? shown_ : 0);
    });
  connect(findingsDock_, &FindingsDock::findingsChanged, this, [this] {
    // The stages' tracks, then the findings' strips.
    review::QualityTracks shown = quality_;
    for (auto& t : review::findingTracks(findingsDock_->findings())) shown.tracks.push_back(std::move(t));
    timeline_->setTracks(shown);
    if (!findingsDock_->findings().findings.empty() && !findingsDock_->isVisible()) findingsDock_->show();
  });
  connect(findingsDock_, &FindingsDock::frameRequested, this, [this](int frame, const QString& serial) {
    setPlaying(false);
    if (!serial.isEmpty() && data_) {
      const auto& cams = data_->sequence().realsense;
      for (int v = 0; v < static_cast<int>(cams.size()); ++v)
        if (QString::fromStdString(cams[static_cast<std::size_t>(v)].serial) == serial && grid_->enlarged() != v) grid_->toggleEnlarged(v);
    }
    requestFrame(frame);
  });
  connect(findingsDock_, &FindingsDock::scanFinished, this, [this](bool ok) {
    statusBar()->showMessage(ok ? QStringLiteral("QA scan: %1 findings").arg(findingsDock_->findings().findings.size()) : findingsDock_->stateText(), 8000);
  });
}

DatasetScanDialog* MainWindow::showDatasetScan() {
  if (!datasetScan_) {
    datasetScan_ = new DatasetScanDialog(this);
    if (data_) datasetScan_->setFolder(QString::fromStdString(data_->sequence().dataset_root.string()));
    connect(datasetScan_, &DatasetScanDialog::openRequested, this, [this](const QString& recording, int frame) {
      // Opened in the background: the frame is asked for once it is shown.
      auto* once = new QObject(this);
      connect(this, &MainWindow::sequenceOpened, once, [this, once, frame](const QString&) {
        requestFrame(std::min(frame, std::max(0, numFrames() - 1)));
        once->deleteLater();
      });
      connect(this, &MainWindow::openFailed, once, [once](const QString&) { once->deleteLater(); });
      openSequence(recording);
    });
  }
  datasetScan_->show();
  datasetScan_->raise();
  return datasetScan_;
}

}  // namespace hocap::studio
