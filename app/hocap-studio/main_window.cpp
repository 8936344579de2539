#include "main_window.h"
#include "quality_report_dock.h"
#include "run_recorder.h"

#include <QAction>
#include <QActionGroup>
#include <QApplication>
#include <QComboBox>
#include <QCloseEvent>
#include <QDialog>
#include <QDockWidget>
#include <QFileDialog>
#include <QFutureWatcher>
#include <QHeaderView>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QProgressDialog>
#include <QSettings>
#include <QSplitter>
#include <QStatusBar>
#include <QTableView>
#include <QTableWidget>
#include <QVBoxLayout>
#include <QtConcurrent>
#include <atomic>

#include "annotation_controller.h"
#include "camera_grid.h"
#include "pipeline_panel.h"
#include "demo_sequence.h"
#include "findings_dock.h"
#include "frame_prefetcher.h"
#include "import_bag_dialog.h"
#include "problem_guard.h"
#include "problem_table_model.h"
#include "review/scene_builder.h"
#include "scene_feeder.h"
#include "scene_view.h"
#include "shortcuts.h"
#include "timeline.h"

namespace hocap::studio {

namespace {
constexpr int kAhead = 12;        // frames decoded ahead of the cursor while playing
constexpr int kMaxRecent = 8;
// Problems listed at most: a recording broken on every frame still leaves the dock usable.
constexpr std::size_t kMaxProblems = 1000;

// Opening a sequence off the UI thread: whatever the readers throw becomes a problem of the
// folder (QFuture::result() would rethrow it into the slot, which aborts the window).
OpenedSequence openInBackground(const QString& folder) {
  OpenedSequence o;
  o.folder = folder;
  try {
    o.data = review::ReviewData::open(folder.toStdString(), {}, o.problems);
    if (!o.data) return o;
    o.setup = review::buildSceneSetup(*o.data, &o.problems);
    o.quality = review::readQualityTracks(folder.toStdString(), o.data->numFrames());
    o.problems.insert(o.problems.end(), o.quality.problems.begin(), o.quality.problems.end());
  } catch (const std::exception& e) {
    o.data.reset();
    o.problems.push_back(views::problemOf(e, folder.toStdString()));
  } catch (...) {
    o.data.reset();
    o.problems.push_back({folder.toStdString(), "cannot be opened: an unknown error", -1});
  }
  return o;
}
}  // namespace

MainWindow::MainWindow(QWidget* parent, bool restoreLayout) : QMainWindow(parent) {
  setWindowTitle(QStringLiteral("HO-Cap Studio"));
  grid_ = new views::CameraGrid;
  scene_ = new views::SceneView;
  timeline_ = new views::Timeline;
  hsplit_ = new QSplitter(Qt::Horizontal);
  hsplit_->addWidget(grid_);
  hsplit_->addWidget(scene_);
  hsplit_->setStretchFactor(0, 3);
  hsplit_->setStretchFactor(1, 2);
  vsplit_ = new QSplitter(Qt::Vertical);
  vsplit_->addWidget(hsplit_);
  vsplit_->addWidget(timeline_);
  vsplit_->setStretchFactor(0, 4);
  vsplit_->setStretchFactor(1, 1);
  setCentralWidget(vsplit_);

  problemModel_ = new views::ProblemTableModel(this);
  auto* table = new QTableView;
  table->setModel(problemModel_);
  table->horizontalHeader()->setStretchLastSection(true);
  table->verticalHeader()->hide();
  problemDock_ = new QDockWidget(QStringLiteral("Problems"), this);
  problemDock_->setObjectName(QStringLiteral("problems"));
  problemDock_->setWidget(table);
  addDockWidget(Qt::BottomDockWidgetArea, problemDock_);
  problemDock_->hide();

  connect(&views::ProblemReporter::instance(), &views::ProblemReporter::found, this, &MainWindow::addProblem);

  status_ = new QLabel(QStringLiteral("Open a sequence (File > Open) or the demo (File > Open demo)"));
  statusBar()->addWidget(status_, 1);

  connect(timeline_, &views::Timeline::frameRequested, this, [this](int f) {
    setPlaying(false);
    requestFrame(f);
  });
  connect(timeline_, &views::Timeline::playToggled, this, &MainWindow::setPlaying);
  connect(grid_, &views::CameraGrid::enlargedChanged, this, [this](int view) {
    if (!prefetcher_) return;
    // The enlarged feed at full size, so zooming in shows real pixels.
    for (int v = 0; v < grid_->tileCount(); ++v) prefetcher_->setReduce(v, v == view ? 1 : 0);
    stale_ = true;
    requestFrame(shown_);
  });
  connect(scene_, &views::SceneView::frameRendered, this, [this](int f) {
    sceneShown_ = f;
    emit sceneShown(f);
  });
  refineTimer_.setSingleShot(true);
  refineTimer_.setInterval(350);
  connect(&refineTimer_, &QTimer::timeout, this, [this] {
    if (feeder_ && !playing_ && shown_ >= 0) feeder_->request(shown_, review::CloudDetail::Fine);
  });
  connect(&clock_, &PlaybackClock::tick, this, &MainWindow::tick);

  buildMenus();
  buildAnnotation();
  buildValidation();
  buildQa();
  QSettings s;
  const bool restore = restoreLayout && s.contains("window/geometry");
  if (restore) {
    restoreGeometry(s.value("window/geometry").toByteArray());
    restoreState(s.value("window/state").toByteArray());
    hsplit_->restoreState(s.value("window/hsplit").toByteArray());
    vsplit_->restoreState(s.value("window/vsplit").toByteArray());
  } else {
    resize(1800, 1000);
    // The feeds and the 3D view get most of the window; the timeline scrolls its tracks.
    vsplit_->setSizes({height() * 7 / 10, height() * 3 / 10});
    hsplit_->setSizes({width() * 11 / 20, width() * 9 / 20});
  }
  if (restoreLayout && s.contains("view/layers")) layers_ = s.value("view/layers").toUInt();
  for (auto* a : layerActions_) a->setChecked(layers_ & a->data().toUInt());
}

MainWindow::~MainWindow() {
  // A run still going reads the sequence: it stops (under a second) before anything is freed.
  pipelinePanel_->setSequence(nullptr, {});
  annotation_->autosaveNow();
  if (demoCancel_) *demoCancel_ = true;  // a demo being made stops at its next frame
  clock_.stop();
  delete feeder_;  // its thread emits into this window: stop it first
  feeder_ = nullptr;
  delete prefetcher_;
  prefetcher_ = nullptr;
}

int MainWindow::numFrames() const { return data_ ? data_->numFrames() : 0; }

void MainWindow::buildMenus() {
  auto* file = menuBar()->addMenu(QStringLiteral("&File"));
  file->addAction(QStringLiteral("&Open sequence..."), QKeySequence::Open, this, [this] {
    const QString dir = QFileDialog::getExistingDirectory(this, QStringLiteral("Open a HO-Cap sequence (subject_N/<date>)"), folder_);
    if (!dir.isEmpty()) openSequence(dir);
  });
  file->addAction(QStringLiteral("Open &demo"), this, &MainWindow::openDemo);
  file->addAction(QStringLiteral("&Import ROS bag..."), QKeySequence(QStringLiteral("Ctrl+I")), this, &MainWindow::showImportBag);
  recentMenu_ = file->addMenu(QStringLiteral("Open &recent"));
  refreshRecentMenu();
  file->addSeparator();
  file->addAction(QStringLiteral("&Quit"), QKeySequence::Quit, this, &QWidget::close);

  auto* view = menuBar()->addMenu(QStringLiteral("&View"));
  auto addLayer = [&](const QString& name, const QString& key, review::Layer layer) {
    auto* a = view->addAction(name);
    a->setShortcut(QKeySequence(key));
    a->setCheckable(true);
    a->setData(static_cast<unsigned>(layer));
    connect(a, &QAction::toggled, this, [this, layer](bool on) { toggleLayer(layer, on); });
    layerActions_.push_back(a);
  };
  addLayer(QStringLiteral("&Masks"), QStringLiteral("M"), review::kMasks);
  addLayer(QStringLiteral("Hand &keypoints"), QStringLiteral("K"), review::kKeypoints);
  addLayer(QStringLiteral("Object mesh &outlines"), QStringLiteral("O"), review::kMeshes);
  addLayer(QStringLiteral("&Depth colour map"), QStringLiteral("D"), review::kDepth);
  view->addSeparator();
  for (int v = 0; v < 9; ++v) {
    auto* a = view->addAction(QStringLiteral("Enlarge feed %1").arg(v + 1));
    a->setShortcut(QKeySequence(QString::number(v + 1)));
    connect(a, &QAction::triggered, this, [this, v] { grid_->toggleEnlarged(v); });
  }
  // Esc backs out of one thing at a time: an enlarged feed first, then the timeline's range.
  view->addAction(QStringLiteral("Back to the grid / clear the range"), QKeySequence(Qt::Key_Escape), this, [this] {
    if (grid_->enlarged() >= 0) grid_->toggleEnlarged(grid_->enlarged());
    else if (timeline_->hasRange()) timeline_->clearRange();
  });
  view->addSeparator();
  view->addAction(QStringLiteral("&Reset 3D view"), QKeySequence(QStringLiteral("R")), this, [this] { scene_->resetView(); });
  lookMenu_ = view->addMenu(QStringLiteral("&Look through camera"));
  view->addAction(problemDock_->toggleViewAction());

  auto* play = menuBar()->addMenu(QStringLiteral("&Playback"));
  play->addAction(QStringLiteral("Play / pause"), QKeySequence(Qt::Key_Space), this, [this] { setPlaying(!playing_); });
  play->addAction(QStringLiteral("Next frame"), QKeySequence(Qt::Key_Right), this, [this] { stepBy(1); });
  play->addAction(QStringLiteral("Previous frame"), QKeySequence(Qt::Key_Left), this, [this] { stepBy(-1); });
  play->addAction(QStringLiteral("10 frames on"), QKeySequence(Qt::SHIFT | Qt::Key_Right), this, [this] { stepBy(10); });
  play->addAction(QStringLiteral("10 frames back"), QKeySequence(Qt::SHIFT | Qt::Key_Left), this, [this] { stepBy(-10); });
  play->addAction(QStringLiteral("First frame"), QKeySequence(Qt::Key_Home), this, [this] { setPlaying(false), requestFrame(0); });
  play->addAction(QStringLiteral("Last frame"), QKeySequence(Qt::Key_End), this, [this] { setPlaying(false), requestFrame(numFrames() - 1); });
  play->addAction(QStringLiteral("Next worst frame"), QKeySequence(QStringLiteral("N")), this, [this] { timeline_->jumpToNextWorst(); });

  auto* help = menuBar()->addMenu(QStringLiteral("&Help"));
  help->addAction(QStringLiteral("&Shortcuts"), QKeySequence(QStringLiteral("F1")), this, &MainWindow::showShortcuts);
  help->addAction(QStringLiteral("&About"), this, [this] {
    QMessageBox::about(this, QStringLiteral("HO-Cap Studio"),
                       QStringLiteral("HO-Cap Studio: multi-view RGB-D hand-object annotation and review."));
  });
}

void MainWindow::showShortcuts() {
  QDialog d(this);
  d.setWindowTitle(QStringLiteral("Shortcuts"));
  auto* t = new QTableWidget(static_cast<int>(shortcutList().size()), 2, &d);
  t->setHorizontalHeaderLabels({QStringLiteral("Key"), QStringLiteral("Action")});
  for (int i = 0; i < static_cast<int>(shortcutList().size()); ++i) {
    t->setItem(i, 0, new QTableWidgetItem(shortcutList()[static_cast<std::size_t>(i)].keys));
    t->setItem(i, 1, new QTableWidgetItem(shortcutList()[static_cast<std::size_t>(i)].action));
  }
  t->horizontalHeader()->setStretchLastSection(true);
  t->verticalHeader()->hide();
  t->setEditTriggers(QAbstractItemView::NoEditTriggers);
  auto* l = new QVBoxLayout(&d);
  l->addWidget(t);
  d.resize(460, 520);
  d.exec();
}

void MainWindow::refreshRecentMenu() {
  recentMenu_->clear();
  const QStringList recent = QSettings().value("recent").toStringList();
  for (const auto& r : recent) recentMenu_->addAction(r, this, [this, r] { openSequence(r); });
  recentMenu_->setEnabled(!recent.isEmpty());
}

void MainWindow::addRecent(const QString& folder) {
  QSettings s;
  QStringList recent = s.value("recent").toStringList();
  recent.removeAll(folder);
  recent.prepend(folder);
  while (recent.size() > kMaxRecent) recent.removeLast();
  s.setValue("recent", recent);
  refreshRecentMenu();
}

void MainWindow::openSequence(const QString& folder) {
  if (pipelinePanel_->isRunning()) {
    // Its undo step and its results belong to the sequence it runs on.
    status_->setText(QStringLiteral("A run is going: cancel it (Pipeline > Cancel) before opening another sequence"));
    emit openFailed(QStringLiteral("a run is going"));
    return;
  }
  setPlaying(false);
  status_->setText(QStringLiteral("Opening %1 ...").arg(folder));
  QApplication::setOverrideCursor(Qt::BusyCursor);
  auto* watcher = new QFutureWatcher<OpenedSequence>(this);
  const int serial = ++openSerial_;
  connect(watcher, &QFutureWatcher<OpenedSequence>::finished, this, [this, watcher, serial] {
    QApplication::restoreOverrideCursor();
    OpenedSequence o = watcher->result();
    watcher->deleteLater();
    if (serial != openSerial_) return;  // a later open superseded this one
    if (!o.data) {
      QString why = o.problems.empty() ? QStringLiteral("not a sequence folder") : QString::fromStdString(o.problems.front().file + ": " + o.problems.front().message);
      status_->setText(QStringLiteral("Cannot open %1: %2").arg(o.folder, why));
      problemModel_->setProblems(o.problems);
      problemDock_->setVisible(!o.problems.empty());
      emit openFailed(why);
      return;
    }
    adopt(std::move(o));
  });
  // Reading poses, meshes and MANO takes a moment: never on the UI thread.
  watcher->setFuture(QtConcurrent::run([folder] { return openInBackground(folder); }));
}

void MainWindow::addProblem(const io::Problem& problem) {
  if (!data_) return;  // a late report of a sequence no longer open
  // Once per file and message: a view broken the same way on every frame is one row.
  for (const auto& p : problems_)
    if (p.file == problem.file && p.message == problem.message) return;
  if (problems_.size() >= kMaxProblems) return;
  problems_.push_back(problem);
  if (problems_.size() == kMaxProblems) problems_.push_back({problem.file, "more problems than are listed here (the first " + std::to_string(kMaxProblems) + ")", -1});
  problemModel_->setProblems(problems_);
  if (!problemDock_->isVisible()) {
    problemDock_->show();
    resizeDocks({problemDock_}, {std::min(200, 60 + 26 * static_cast<int>(problems_.size()))}, Qt::Vertical);
  }
  updateStatus();
}

void MainWindow::adopt(OpenedSequence o) {
  setPlaying(false);
  pendingScene_.reset();
  delete feeder_;
  delete prefetcher_;
  const bool reload = reloading_ && o.folder == folder_;
  reloading_ = false;
  const int keepFrame = shown_;
  data_ = o.data;
  qualityDock_->setRecording(data_);
  quality_ = o.quality;
  folder_ = o.folder;
  problems_ = o.problems;
  prefetcher_ = new views::FramePrefetcher(data_, 2);
  prefetcher_->setLayers(layers_);
  // Calls queued by the previous sequence's threads still arrive after they are deleted:
  // each connection knows which open it belongs to and drops the others.
  const int serial = openSerial_;
  connect(prefetcher_, &views::FramePrefetcher::frameReady, this, [this, serial](int f) {
    if (serial == openSerial_) onFrameReady(f);
  });
  feeder_ = new SceneFeeder(data_);
  connect(
      feeder_, &SceneFeeder::sceneReady, this,
      [this, serial](std::shared_ptr<const review::SceneFrame> scene, review::CloudDetail detail) {
        if (serial == openSerial_) onSceneReady(std::move(scene), detail);
      },
      Qt::QueuedConnection);
  grid_->setViews(*data_);
  // The 3D view builds meshes and loads textures: a bad one is listed, the rest still shows.
  views::guarded(o.folder.toStdString(), [&] { scene_->setSetup(o.setup); });
  if (!reload) scene_->resetView();
  lookMenu_->clear();
  for (int i = 0; i < static_cast<int>(o.setup.cameras.size()); ++i)
    lookMenu_->addAction(QString::fromStdString(o.setup.cameras[static_cast<std::size_t>(i)].serial), this,
                         [this, i] { scene_->lookThroughCamera(i); });
  timeline_->setNumFrames(data_->numFrames());
  timeline_->setTracks(o.quality);
  findingsDock_->setRecording(data_->sequence().folder, data_->numFrames());
  const auto before = runs_ ? runs_->takeQualityBefore() : std::nullopt;
  if (reload && before) timeline_->setComparison(*before);
  else timeline_->clearComparison();
  problemModel_->setProblems(problems_);
  problemDock_->setVisible(!problems_.empty());
  // A few rows are enough to see what is broken; the feeds keep the room.
  if (!problems_.empty()) resizeDocks({problemDock_}, {std::min(200, 60 + 26 * static_cast<int>(problems_.size()))}, Qt::Vertical);
  setWindowTitle(QStringLiteral("HO-Cap Studio - %1").arg(QString::fromStdString(data_->sequence().folder.filename().string())));
  if (!reload) {
    const QSignalBlocker b(objectBox_);
    objectBox_->clear();
    for (const auto& obj : data_->sequence().objects)
      objectBox_->addItem(QString::fromStdString(obj.id + "  " + obj.name));
    // The session reads prompts, fixes and the undo history: what it cannot read it lists.
    views::guarded(o.folder.toStdString(), [&] { annotation_->setData(data_); });
  } else {
    views::guarded(o.folder.toStdString(), [&] { annotation_->refreshData(data_); });
  }
  pipelinePanel_->setSequence(&data_->sequence(), data_->sequence().folder);
  if (reload && selection_.second > selection_.first && selection_.second <= numFrames()) {
    // The selection outlives a re-read: the next range run is one click away.
    timeline_->setRange(selection_.first, selection_.second);
    pipelinePanel_->setRange(selection_.first, selection_.second);
  } else if (!reload) {
    selection_ = {0, 0};
  }
  if (!reload) addRecent(folder_);
  shown_ = target_ = sceneShown_ = -1;
  stale_ = false;
  const int start = reload ? keepFrame : (annotation_->session() ? annotation_->session()->state().value("frame", 0) : 0);
  requestFrame(std::clamp(start, 0, std::max(0, numFrames() - 1)));
  grid_->setFocus();
  if (reload) emit sequenceReloaded();
  else emit sequenceOpened(folder_);
}

ImportBagDialog* MainWindow::showImportBag() {
  if (!importBag_) {
    importBag_ = new ImportBagDialog(this);
    connect(importBag_, &ImportBagDialog::openRequested, this, [this](const QString& seq) {
      importBag_->close();
      openSequence(seq);
    });
  }
  importBag_->show();
  importBag_->raise();
  return importBag_;
}

void MainWindow::openDemo() {
  const auto cached = cachedDemoSequence();
  if (!cached.empty()) return openSequence(QString::fromStdString(cached.string()));
  auto* dialog = new QProgressDialog(QStringLiteral("Making the demo sequence (first start only)..."), QStringLiteral("Cancel"), 0, 100, this);
  dialog->setWindowModality(Qt::WindowModal);
  dialog->setMinimumDuration(0);
  dialog->setAutoClose(false);
  auto cancel = std::make_shared<std::atomic<bool>>(false);
  demoCancel_ = cancel;
  connect(dialog, &QProgressDialog::canceled, this, [cancel] { *cancel = true; });
  auto* watcher = new QFutureWatcher<QString>(this);
  connect(watcher, &QFutureWatcher<QString>::finished, this, [this, watcher, dialog] {
    const QString result = watcher->result();
    watcher->deleteLater();
    dialog->deleteLater();
    if (result.startsWith(QStringLiteral("error:"))) {
      status_->setText(QStringLiteral("Demo not made: ") + result.mid(6));
      emit openFailed(result.mid(6));
      return;
    }
    openSequence(result);
  });
  QPointer<QProgressDialog> guard(dialog);
  watcher->setFuture(QtConcurrent::run([cancel, guard] {
    try {
      const auto seq = makeDemoSequence(
          [guard](int done, int total, const std::string& what) {
            QMetaObject::invokeMethod(qApp, [guard, done, total, text = QString::fromStdString(what)] {
              if (!guard) return;
              guard->setMaximum(std::max(1, total));
              guard->setValue(done);
              guard->setLabelText(text);
            });
          },
          *cancel);
      return QString::fromStdString(seq.string());
    } catch (const std::exception& e) {
      return QStringLiteral("error:") + QString::fromUtf8(e.what());
    }
  }));
}

void MainWindow::setLayers(review::Layers layers) {
  for (auto* a : layerActions_) {
    const QSignalBlocker block(a);
    a->setChecked(layers & a->data().toUInt());
  }
  layers_ = layers;
  QSettings().setValue("view/layers", layers_);
  if (!prefetcher_) return;
  prefetcher_->setLayers(layers_);
  if (shown_ >= 0) {
    stale_ = true;  // the same frame again, with the new layers
    requestFrame(shown_);
  }
}

void MainWindow::toggleLayer(review::Layer layer, bool on) { setLayers(on ? (layers_ | layer) : (layers_ & ~static_cast<unsigned>(layer))); }

void MainWindow::requestFrame(int frame) {
  if (!prefetcher_ || numFrames() == 0) return;
  frame = std::clamp(frame, 0, numFrames() - 1);
  target_ = frame;
  if (prefetcher_->request(frame, playing_ ? kAhead : 4, 1)) displayFrame(frame);
}

void MainWindow::onFrameReady(int frame) {
  if (frame != target_ || (frame == shown_ && !stale_)) return;
  displayFrame(frame);
  if (playing_ && waitingForFrame_) {
    waitingForFrame_ = false;
    clock_.scheduleNext();
  }
}

void MainWindow::displayFrame(int frame) {
  const auto g = prefetcher_->frame(frame);
  if (!g) return;
  views::guarded(folder_.toStdString(), [&] { grid_->showFrame(*g); }, frame);
  if (frame != shown_) refineTimer_.stop();
  shown_ = frame;
  stale_ = false;
  timeline_->setFrame(frame);
  // The 3D view renders on this thread too (software GL: tens of ms a frame): while playing
  // it gets at most a sixth of the thread, and its new frame lands together with a grid
  // frame so the window is composed once for both.
  if (playing_ && pendingScene_) {
    views::guarded(folder_.toStdString(), [&] { scene_->showFrame(*pendingScene_); }, pendingScene_->frame);
    pendingScene_.reset();
  }
  const double minInterval = playing_ ? std::max(180.0, 6.0 * scene_->lastRenderMs()) : 0.0;
  if (!sceneClock_.isValid() || static_cast<double>(sceneClock_.elapsed()) >= minInterval) {
    sceneClock_.restart();
    feeder_->request(frame, review::CloudDetail::Coarse);
  }
  ++fpsFrames_;
  if (!fpsClock_.isValid() || fpsClock_.elapsed() > 1000) {
    fps_ = fpsClock_.isValid() ? fpsFrames_ * 1000.0 / static_cast<double>(std::max<qint64>(1, fpsClock_.elapsed())) : 0;
    fpsClock_.restart();
    fpsFrames_ = 0;
    updateStatus();
  }
  emit frameShown(frame);
}

void MainWindow::onSceneReady(std::shared_ptr<const review::SceneFrame> s, review::CloudDetail detail) {
  if (!s || !data_) return;
  if (playing_) {
    pendingScene_ = std::move(s);
    return;
  }
  views::guarded(folder_.toStdString(), [&] { scene_->showFrame(*s); }, s->frame);
  // Paused on a frame shown coarse while playing: refine it.
  // The finer cloud renders several times slower: only once the user rests on a frame, so
  // scrubbing and jumping never wait behind it.
  if (!playing_ && detail == review::CloudDetail::Coarse && s->frame == shown_) refineTimer_.start();
}

// One frame further at each of the clock's ticks (PlaybackClock keeps the pace).
void MainWindow::tick() {
  if (!data_ || !playing_) return;
  int next = shown_ + 1;
  if (next >= numFrames()) {
    if (!loop_) return setPlaying(false);
    next = 0;
  }
  target_ = next;
  if (prefetcher_->request(next, kAhead, 1)) {
    displayFrame(next);
    clock_.scheduleNext();
  } else {
    // Not decoded yet: onFrameReady shows it and ticks on (no polling while waiting).
    ++stalls_;
    waitingForFrame_ = true;
  }
}

void MainWindow::setPlaying(bool on) {
  if (on && (!data_ || numFrames() < 2)) return;
  playing_ = on;
  waitingForFrame_ = false;
  timeline_->setPlaying(on);
  if (!on && data_ && shown_ >= 0) {
    pendingScene_.reset();
    sceneClock_.invalidate();
    feeder_->request(shown_, review::CloudDetail::Coarse);  // paused: refined when the user rests
  }
  if (on) clock_.start();
  else clock_.stop();
  updateStatus();
}

void MainWindow::stepBy(int delta) {
  setPlaying(false);
  requestFrame((shown_ < 0 ? 0 : shown_) + delta);
}

void MainWindow::updateStatus() {
  if (!data_) return;
  QString text = QStringLiteral("frame %1 / %2").arg(shown_).arg(numFrames() - 1);
  if (playing_) text += QStringLiteral("  |  %1 frames/s").arg(fps_, 0, 'f', 1);
  text += QStringLiteral("  |  3D %1 ms").arg(scene_->lastRenderMs(), 0, 'f', 0);
  if (!problems_.empty())
    text += problems_.size() == 1 ? QStringLiteral("  |  1 problem (View > Problems)") : QStringLiteral("  |  %1 problems (View > Problems)").arg(problems_.size());
  status_->setText(text);
}

void MainWindow::closeEvent(QCloseEvent* event) {
  annotation_->autosaveNow();
  // A running bag import stops at its next checkpoint (Import resumes it next time).
  if (importBag_ && importBag_->running()) importBag_->cancelImport();
  QSettings s;
  s.setValue("window/geometry", saveGeometry());
  s.setValue("window/state", saveState());
  s.setValue("window/hsplit", hsplit_->saveState());
  s.setValue("window/vsplit", vsplit_->saveState());
  QMainWindow::closeEvent(event);
}

}  // namespace hocap::studio
