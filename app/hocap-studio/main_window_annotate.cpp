// The annotation half of the main window: the Annotate toolbar and menu (modes, the object,
// fixes), Edit > Undo/Redo, the pipeline dock and its runs (a RunRecorder makes each one undo
// step; the sequence is read again after).
#include <QActionGroup>
#include <QComboBox>
#include <QDockWidget>
#include <QDialog>
#include <QLabel>
#include <QMessageBox>
#include <QVBoxLayout>
#include <QMenuBar>
#include <QStatusBar>
#include <QToolBar>

#include "annotation_controller.h"
#include "pipeline/stage_names.h"
#include "camera_grid.h"
#include "frame_prefetcher.h"
#include "main_window.h"
#include "object_picker.h"
#include "objects/object_attach.h"
#include "objects/object_registry.h"
#include "pipeline_panel.h"
#include "review/fixes.h"
#include "run_recorder.h"
#include "timeline.h"

namespace hocap::studio {

using Mode = AnnotationController::Mode;

void MainWindow::buildAnnotation() {
  annotation_ = new AnnotationController(grid_, this);
  connect(this, &MainWindow::frameShown, annotation_, &AnnotationController::onFrameShown);
  connect(annotation_, &AnnotationController::message, this, [this](const QString& m) { statusBar()->showMessage(m, 8000); });
  connect(annotation_, &AnnotationController::filesChanged, this, [this](bool results) {
    if (results) return reloadSequence();
    if (!prefetcher_) return;
    prefetcher_->clear();  // a painted mask: the feeds decode again
    stale_ = true;
    requestFrame(shown_);
  });

  pipelinePanel_ = new views::PipelinePanel;
  pipelineDock_ = new QDockWidget(QStringLiteral("Pipeline"), this);
  pipelineDock_->setObjectName(QStringLiteral("pipeline"));
  pipelineDock_->setWidget(pipelinePanel_);
  addDockWidget(Qt::RightDockWidgetArea, pipelineDock_);
  pipelineDock_->hide();
  runs_ = new RunRecorder(this, pipelinePanel_);
  connect(runs_, &RunRecorder::message, this, [this](const QString& m) { statusBar()->showMessage(m, 10000); });
  connect(runs_, &RunRecorder::resultsWritten, this, &MainWindow::reloadSequence);
  connect(timeline_, &views::Timeline::rangeSelected, this, [this](int b, int e) {
    selection_ = {b, e};
    pipelinePanel_->setRange(b, e);
    statusBar()->showMessage(QStringLiteral("Frames %1:%2 selected (%3 frames): Pipeline > Run on range, A marks the object absent, S swaps the hands")
                                 .arg(b).arg(e).arg(e - b), 8000);
  });
  connect(timeline_, &views::Timeline::rangeCleared, this, [this] {
    selection_ = {0, 0};
    pipelinePanel_->clearRange();
  });

  auto* edit = menuBar()->addMenu(QStringLiteral("&Edit"));
  // The Edit menu sits after File, as everywhere.
  menuBar()->insertMenu(menuBar()->actions().at(1), edit);
  undoAction_ = edit->addAction(QStringLiteral("&Undo"), QKeySequence::Undo, annotation_, &AnnotationController::undo);
  redoAction_ = edit->addAction(QStringLiteral("&Redo"), QKeySequence(QStringLiteral("Ctrl+Shift+Z")), annotation_, &AnnotationController::redo);
  auto updateHistory = [this] {
    auto* s = annotation_->session();
    const bool busy = pipelinePanel_->isRunning();
    undoAction_->setEnabled(s && s->canUndo() && !busy);
    redoAction_->setEnabled(s && s->canRedo() && !busy);
    undoAction_->setText(s && s->canUndo() ? QStringLiteral("&Undo %1").arg(QString::fromStdString(s->undoText())) : QStringLiteral("&Undo"));
    redoAction_->setText(s && s->canRedo() ? QStringLiteral("&Redo %1").arg(QString::fromStdString(s->redoText())) : QStringLiteral("&Redo"));
  };
  connect(annotation_, &AnnotationController::historyChanged, this, updateHistory);
  connect(pipelinePanel_, &views::PipelinePanel::jobStarted, this, updateHistory);
  connect(pipelinePanel_, &views::PipelinePanel::jobFinished, this, updateHistory);
  updateHistory();

  auto* menu = menuBar()->addMenu(QStringLiteral("&Annotate"));
  menuBar()->insertMenu(menuBar()->actions().at(menuBar()->actions().size() - 2), menu);
  annotateBar_ = addToolBar(QStringLiteral("Annotate"));
  annotateBar_->setObjectName(QStringLiteral("annotate"));
  modeGroup_ = new QActionGroup(this);
  auto addMode = [&](const QString& name, const QString& key, Mode mode, const QString& tip) {
    auto* a = menu->addAction(name);
    a->setShortcut(QKeySequence(key));
    a->setCheckable(true);
    a->setToolTip(QStringLiteral("%1 (%2): %3").arg(QString(name).remove('&'), key, tip));
    a->setData(static_cast<int>(mode));
    modeGroup_->addAction(a);
    annotateBar_->addAction(a);
    connect(a, &QAction::triggered, this, [this, mode] { annotation_->setMode(mode); });
    return a;
  };
  addMode(QStringLiteral("&View"), QStringLiteral("V"), Mode::Review, QStringLiteral("click a feed to enlarge it"))->setChecked(true);
  addMode(QStringLiteral("&Prompt"), QStringLiteral("P"), Mode::Prompt,
          QStringLiteral("left click: positive point, right click: negative, drag a point to move it, double-click removes it"));
  addMode(QStringLiteral("&Brush"), QStringLiteral("B"), Mode::Brush, QStringLiteral("paint the object into this frame's mask"));
  addMode(QStringLiteral("&Erase"), QStringLiteral("E"), Mode::Erase, QStringLiteral("erase the object from this frame's mask"));
  addMode(QStringLiteral("&Joints"), QStringLiteral("J"), Mode::Joints, QStringLiteral("drag a hand joint to where it is; it is held when hand-fit runs again"));
  connect(annotation_, &AnnotationController::modeChanged, this, [this](Mode m) {
    for (auto* a : modeGroup_->actions())
      if (a->data().toInt() == static_cast<int>(m)) a->setChecked(true);
  });
  annotateBar_->addSeparator();
  annotateBar_->addWidget(new QLabel(QStringLiteral(" Object ")));
  objectBox_ = new QComboBox;
  objectBox_->setMinimumContentsLength(22);
  objectBox_->setEditable(true);  // type to search by id or name
  objectBox_->setInsertPolicy(QComboBox::NoInsert);
  annotateBar_->addWidget(objectBox_);
  connect(objectBox_, &QComboBox::activated, this, [this](int i) { annotation_->setObject(i); });
  connect(annotation_, &AnnotationController::objectChanged, this, [this](int k) {
    const QSignalBlocker b(objectBox_);
    objectBox_->setCurrentIndex(k);
  });
  auto* handBox = new QComboBox;
  handBox->addItems({QStringLiteral("right hand"), QStringLiteral("left hand")});
  annotateBar_->addWidget(handBox);
  connect(handBox, &QComboBox::activated, annotation_, &AnnotationController::setHand);

  menu->addSeparator();
  menu->addAction(QStringLiteral("Next object"), QKeySequence(QStringLiteral("]")), this, [this] {
    if (objectBox_->count()) annotation_->setObject((annotation_->object() + 1) % objectBox_->count());
  });
  menu->addAction(QStringLiteral("Previous object"), QKeySequence(QStringLiteral("[")), this, [this] {
    if (objectBox_->count()) annotation_->setObject((annotation_->object() + objectBox_->count() - 1) % objectBox_->count());
  });
  menu->addAction(QStringLiteral("Other hand"), QKeySequence(QStringLiteral("H")), this, [this, handBox] {
    annotation_->setHand(1 - annotation_->hand());
    handBox->setCurrentIndex(annotation_->hand());
  });
  menu->addSeparator();
  auto needSelection = [this](const char* what) {
    if (selection_.second > selection_.first) return true;
    statusBar()->showMessage(QStringLiteral("Drag across the timeline first to select the frames to %1").arg(what), 8000);
    return false;
  };
  menu->addAction(QStringLiteral("Object &absent in the selection"), QKeySequence(QStringLiteral("A")), this, [this, needSelection] {
    if (needSelection("mark")) annotation_->markAbsent(selection_.first, selection_.second);
  });
  menu->addAction(QStringLiteral("Object present again in the selection"), QKeySequence(QStringLiteral("Shift+A")), this, [this, needSelection] {
    if (needSelection("mark")) annotation_->markAbsent(selection_.first, selection_.second, true);
  });
  menu->addAction(QStringLiteral("&Swap left and right in the selection"), QKeySequence(QStringLiteral("S")), this, [this, needSelection] {
    if (needSelection("swap")) annotation_->swapHands(selection_.first, selection_.second);
  });
  menu->addSeparator();
  // Nudges of the current object's pose on this frame (held as a fix): 1 mm and 1 degree steps.
  auto nudge = [&](const QString& name, const QString& key, double dx, double dy, double dz, double deg) {
    menu->addAction(name, QKeySequence(key), this, [this, dx, dy, dz, deg] { annotation_->nudgeObject(dx, dy, dz, deg); });
  };
  nudge(QStringLiteral("Move object -x 1 mm"), QStringLiteral("Alt+Left"), -0.001, 0, 0, 0);
  nudge(QStringLiteral("Move object +x 1 mm"), QStringLiteral("Alt+Right"), 0.001, 0, 0, 0);
  nudge(QStringLiteral("Move object +y 1 mm"), QStringLiteral("Alt+Up"), 0, 0.001, 0, 0);
  nudge(QStringLiteral("Move object -y 1 mm"), QStringLiteral("Alt+Down"), 0, -0.001, 0, 0);
  nudge(QStringLiteral("Move object +z 1 mm"), QStringLiteral("Alt+PgUp"), 0, 0, 0.001, 0);
  nudge(QStringLiteral("Move object -z 1 mm"), QStringLiteral("Alt+PgDown"), 0, 0, -0.001, 0);
  nudge(QStringLiteral("Turn object +1 degree about z"), QStringLiteral("Alt+]"), 0, 0, 0, 1);
  nudge(QStringLiteral("Turn object -1 degree about z"), QStringLiteral("Alt+["), 0, 0, 0, -1);
  menu->addAction(QStringLiteral("Release the fixes on this frame"), this, [this] { annotation_->releaseHeld(); });
  menu->addAction(QStringLiteral("&Re-optimise around this frame"), QKeySequence(QStringLiteral("Ctrl+R")), this, [this] { reoptimiseAround(shown_); });
  menu->addAction(QStringLiteral("Object &registry..."), QKeySequence(QStringLiteral("Ctrl+Shift+O")), this, &MainWindow::openRegistry);
  menu->addSeparator();
  menu->addAction(pipelineDock_->toggleViewAction());
  pipelineDock_->toggleViewAction()->setShortcut(QKeySequence(QStringLiteral("F4")));
}

// The objects every lab shares (HO-Cap's 64 and its own): search, add a mesh, choose. The
// registry is opened per use, so two windows never hold a write lock for long.
void MainWindow::openRegistry() {
  std::unique_ptr<objects::ObjectRegistry> registry;
  try {
    registry = std::make_unique<objects::ObjectRegistry>(objects::ObjectRegistry::defaultPath());
  } catch (const std::exception& e) {
    QMessageBox::warning(this, QStringLiteral("Object registry"), QString::fromUtf8(e.what()));
    return;
  }
  QDialog d(this);
  d.setWindowTitle(QStringLiteral("Object registry - %1").arg(QString::fromStdString(registry->file().string())));
  auto* picker = new views::ObjectPicker(*registry, &d);
  auto* l = new QVBoxLayout(&d);
  l->addWidget(picker);
  d.resize(520, 560);
  connect(picker, &views::ObjectPicker::objectChosen, &d, [this, &d, &registry](const QString& id) {
    if (!data_) return d.accept();
    const auto& objects = data_->sequence().objects;
    for (std::size_t k = 0; k < objects.size(); ++k)
      if (objects[k].id == id.toStdString()) {
        annotation_->setObject(static_cast<int>(k));
        return d.accept();
      }
    // Not in the recording yet: "name the object" of a new one is adding it here.
    const auto meta = QString::fromStdString((data_->sequence().folder / "meta.yaml").string());
    if (pipelinePanel_->isRunning()) {
      QMessageBox::information(&d, QStringLiteral("Object registry"), QStringLiteral("%1 can be added once the run has finished.").arg(id));
      return;
    }
    const auto answer = QMessageBox::question(
        &d, QStringLiteral("Add %1 to this recording?").arg(id),
        QStringLiteral("%1 is not one of this recording's objects. Add it?\n\nIts id is appended to object_ids in %2 (the old file is kept "
                       "beside it) and its meshes are written, in metres, to models/%1/. Results of earlier runs hold one object fewer, "
                       "so no poses are shown until the pipeline has run again: prompt it, then run all.")
            .arg(id, meta));
    if (answer != QMessageBox::Yes) return;
    const auto record = registry->find(id.toStdString());
    if (!record) return;
    try {
      objects::attachObject(data_->sequence(), *record);
    } catch (const std::exception& e) {
      QMessageBox::warning(&d, QStringLiteral("Object registry"), QString::fromUtf8(e.what()));
      return;
    }
    // The new object is the one to prompt after the re-open: the session's saved state says so
    // (the controller saves it before it lets go of this recording and reads it back).
    if (auto* session = annotation_->session()) session->state()["object"] = static_cast<int>(objects.size());
    d.accept();
    openSequence(folder_);
    statusBar()->showMessage(QStringLiteral("%1 added to the recording: prompt it (P), then run the pipeline").arg(id), 10000);
  });
  d.exec();
}

void MainWindow::reloadSequence() {
  if (folder_.isEmpty()) return;
  reloading_ = true;
  openSequence(folder_);
}

// The fixes of this frame decide what runs: a held object pose re-tracks the objects, a held
// joint re-fits the hands, both run both; then the joint refinement and the labels follow.
void MainWindow::reoptimiseAround(int frame, int n) {
  if (!data_ || !annotation_->session() || frame < 0) return;
  const auto stages = review::stagesForFixesAt(annotation_->session()->constraints(), frame);
  if (stages.empty()) {
    statusBar()->showMessage(QStringLiteral("No fix on frame %1: nudge the object (Alt+arrows) or drag a joint (J) first").arg(frame), 8000);
    return;
  }
  const auto window = review::fixWindow(frame, n, numFrames());
  const int b = window.begin, e = window.end;
  pipelineDock_->show();
  pipelinePanel_->runStages(stages, b, e);
}

}  // namespace hocap::studio
