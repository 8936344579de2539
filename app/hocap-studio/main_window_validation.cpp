// The Validation menu of the review window: label sets (label_sets.h), keypoint picking
// (KeypointPicking) and the quality report (QualityReportDock), whose worst images open their
// frame in the feeds.
#include <QMenuBar>
#include <QMessageBox>
#include <QStatusBar>

#include "camera_grid.h"
#include "keypoint_picking.h"
#include "label_sets.h"
#include "main_window.h"
#include "quality_report_dock.h"
#include "quality_report_view.h"

namespace hocap::studio {

void MainWindow::buildValidation() {
  auto* menu = new QMenu(QStringLiteral("&Validation"), this);
  QAction* before = nullptr;
  for (auto* a : menuBar()->actions())
    if (a->text() == QStringLiteral("&Help")) before = a;
  menuBar()->insertMenu(before, menu);
  menu->addAction(QStringLiteral("&New label set from this recording..."), this, [this] {
    if (!data_) {
      QMessageBox::information(this, QStringLiteral("New label set"), QStringLiteral("Open a recording first."));
      return;
    }
    if (const QString said = newLabelSetFrom(this, data_->sequence()); !said.isEmpty()) statusBar()->showMessage(said, 8000);
  });
  menu->addAction(QStringLiteral("&Label images..."), QKeySequence(QStringLiteral("Ctrl+L")), this, [this] { openLabelling(this); });
  menu->addSeparator();
  pickAction_ = menu->addAction(QStringLiteral("&Pick object keypoints in the 3D view"));
  pickAction_->setShortcut(QKeySequence(QStringLiteral("Ctrl+K")));
  pickAction_->setCheckable(true);
  picking_ = new KeypointPicking(this, pickAction_);
  menu->addAction(QStringLiteral("Remove the last picked keypoint"), QKeySequence(QStringLiteral("Ctrl+Backspace")), picking_, &KeypointPicking::removeLast);
  connect(this, &MainWindow::sequenceOpened, picking_, &KeypointPicking::drop);
  connect(picking_, &KeypointPicking::saved, this, &MainWindow::keypointsSaved);
  menu->addSeparator();
  qualityDock_ = new QualityReportDock(this);
  menu->addAction(QStringLiteral("Quality &report..."), QKeySequence(QStringLiteral("Ctrl+Shift+Q")), qualityDock_, &QualityReportDock::choose);
  addDockWidget(Qt::RightDockWidgetArea, qualityDock_);
  qualityDock_->hide();
  connect(qualityDock_, &QualityReportDock::ready, this, &MainWindow::qualityReportReady);
  connect(qualityDock_, &QualityReportDock::message, this, [this](const QString& m) { statusBar()->showMessage(m, 8000); });
  connect(qualityDock_->view(), &views::QualityReportView::imageActivated, this, [this](int view, int frame) {
    setPlaying(false);
    // Enlarged first: enlarging asks for the shown frame again at the new size.
    if (grid_->enlarged() != view) grid_->toggleEnlarged(view);
    requestFrame(frame);
  });
}

views::QualityReportView* MainWindow::qualityReport() const { return qualityDock_->view(); }

void MainWindow::runQualityReport(const QString& set, const QString& annotator) {
  qualityDock_->setRecording(data_);
  qualityDock_->run(set, annotator);
}

}  // namespace hocap::studio
