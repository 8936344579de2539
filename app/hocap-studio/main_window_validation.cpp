// The Validation menu of the review window: drawing a label set from the open recording,
// labelling it (a LabellingWindow), and the annotation-quality report against the ground truth
// or a label set, in a dock whose worst images open their frame in the feeds.
#include <QApplication>
#include <QComboBox>
#include <QPointer>
#include <QDialog>
#include <QDialogButtonBox>
#include <QDockWidget>
#include <QFormLayout>
#include <QFutureWatcher>
#include <QInputDialog>
#include <QLineEdit>
#include <QMenuBar>
#include <QMessageBox>
#include <QProgressDialog>
#include <QSettings>
#include <QStatusBar>
#include <QTemporaryDir>
#include <QtConcurrent/QtConcurrent>
#include <algorithm>

#include "annotation_controller.h"
#include "camera_grid.h"
#include "io/atomic_write.h"
#include "scene_view.h"
#include "eval/label_store.h"
#include "eval/object_keypoints.h"
#include "eval/sequence_evaluation.h"
#include "keypoint_picking.h"
#include "labelling_window.h"
#include "main_window.h"
#include "objects/object_registry.h"
#include "quality_report_view.h"
#include "io/layout_paths.h"

namespace hocap::studio {
namespace fs = std::filesystem;

namespace {

QString defaultAnnotator() {
  return QSettings().value(QStringLiteral("labelling/annotator"), qEnvironmentVariable("USER", QStringLiteral("annotator"))).toString();
}

}  // namespace

void MainWindow::buildValidation() {
  auto* menu = new QMenu(QStringLiteral("&Validation"), this);
  QAction* before = nullptr;
  for (auto* a : menuBar()->actions())
    if (a->text() == QStringLiteral("&Help")) before = a;
  menuBar()->insertMenu(before, menu);
  menu->addAction(QStringLiteral("&New label set from this recording..."), this, &MainWindow::newLabelSet);
  menu->addAction(QStringLiteral("&Label images..."), QKeySequence(QStringLiteral("Ctrl+L")), this, &MainWindow::labelImages);
  menu->addSeparator();
  pickAction_ = menu->addAction(QStringLiteral("&Pick object keypoints in the 3D view"));
  pickAction_->setShortcut(QKeySequence(QStringLiteral("Ctrl+K")));
  pickAction_->setCheckable(true);
  picking_ = new KeypointPicking(this, pickAction_);
  menu->addAction(QStringLiteral("Remove the last picked keypoint"), QKeySequence(QStringLiteral("Ctrl+Backspace")), picking_, &KeypointPicking::removeLast);
  connect(this, &MainWindow::sequenceOpened, picking_, &KeypointPicking::drop);
  connect(picking_, &KeypointPicking::saved, this, &MainWindow::keypointsSaved);
  menu->addSeparator();
  menu->addAction(QStringLiteral("Quality &report..."), QKeySequence(QStringLiteral("Ctrl+Shift+Q")), this, &MainWindow::chooseQualityReport);

  qualityView_ = new views::QualityReportView(this);
  qualityDock_ = new QDockWidget(QStringLiteral("Quality"), this);
  qualityDock_->setObjectName(QStringLiteral("qualityDock"));
  qualityDock_->setWidget(qualityView_);
  addDockWidget(Qt::RightDockWidgetArea, qualityDock_);
  qualityDock_->hide();
  qualityView_->setMinimumWidth(500);
  connect(qualityView_, &views::QualityReportView::imageActivated, this, [this](int view, int frame) {
    setPlaying(false);
    // Enlarged first: enlarging asks for the shown frame again at the new size.
    if (grid_->enlarged() != view) grid_->toggleEnlarged(view);
    requestFrame(frame);
  });
}

void MainWindow::newLabelSet() {
  if (!data_) {
    QMessageBox::information(this, QStringLiteral("New label set"), QStringLiteral("Open a recording first."));
    return;
  }
  const auto& seq = data_->sequence();
  bool ok = false;
  const QString name = QInputDialog::getText(this, QStringLiteral("New label set"), QStringLiteral("Name of the set:"), QLineEdit::Normal,
                                             QString::fromStdString(seq.folder.filename().string()) + QStringLiteral("-validation"), &ok);
  if (!ok || name.trimmed().isEmpty()) return;
  const int most = seq.numFrames() * static_cast<int>(seq.realsense.size());
  const int count = QInputDialog::getInt(this, QStringLiteral("New label set"), QStringLiteral("Images (the paper labels 800):"), std::min(800, most),
                                         1, std::max(1, most), 1, &ok);
  if (!ok) return;
  try {
    objects::ObjectRegistry reg(objects::ObjectRegistry::defaultPath());
    const std::uint64_t seed = 1;
    eval::LabelStore(reg).createSet(name.trimmed().toStdString(), seed, eval::sampleLabelImages({&seq}, count, seed));
    statusBar()->showMessage(QStringLiteral("Label set %1: %2 images drawn from %3 views; Validation > Label images to start")
                                 .arg(name.trimmed())
                                 .arg(count)
                                 .arg(seq.realsense.size()),
                             8000);
  } catch (const std::exception& e) {
    QMessageBox::warning(this, QStringLiteral("New label set"), QString::fromUtf8(e.what()));
  }
}

void MainWindow::labelImages() {
  std::vector<eval::LabelSetInfo> sets;
  try {
    objects::ObjectRegistry reg(objects::ObjectRegistry::defaultPath());
    sets = eval::LabelStore(reg).sets();
  } catch (const std::exception& e) {
    QMessageBox::warning(this, QStringLiteral("Label images"), QString::fromUtf8(e.what()));
    return;
  }
  if (sets.empty()) {
    QMessageBox::information(this, QStringLiteral("Label images"),
                             QStringLiteral("There is no label set yet: Validation > New label set, or hocap labels sample."));
    return;
  }
  QDialog d(this);
  d.setWindowTitle(QStringLiteral("Label images"));
  auto* form = new QFormLayout(&d);
  auto* setBox = new QComboBox(&d);
  for (const auto& s : sets) setBox->addItem(QStringLiteral("%1  (%2 images)").arg(QString::fromStdString(s.name)).arg(s.images), QString::fromStdString(s.name));
  auto* who = new QLineEdit(defaultAnnotator(), &d);
  form->addRow(QStringLiteral("Label set"), setBox);
  form->addRow(QStringLiteral("Annotator"), who);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, &d);
  form->addRow(buttons);
  connect(buttons, &QDialogButtonBox::accepted, &d, &QDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, &d, &QDialog::reject);
  if (d.exec() != QDialog::Accepted) return;
  QSettings().setValue(QStringLiteral("labelling/annotator"), who->text().trimmed());
  try {
    auto* w = new LabellingWindow(objects::ObjectRegistry::defaultPath(), setBox->currentData().toString(), who->text(), nullptr);
    w->setAttribute(Qt::WA_DeleteOnClose);
    w->show();
  } catch (const std::exception& e) {
    QMessageBox::warning(this, QStringLiteral("Label images"), QString::fromUtf8(e.what()));
  }
}

void MainWindow::chooseQualityReport() {
  if (!data_) {
    QMessageBox::information(this, QStringLiteral("Quality report"), QStringLiteral("Open a recording first."));
    return;
  }
  // What to measure against: the ground truth where there is one, each annotator of each set.
  QStringList items;
  std::vector<std::pair<QString, QString>> refs;
  if (fs::exists(data_->sequence().folder / io::paths::kGroundTruth)) items << QStringLiteral("Ground truth"), refs.emplace_back();
  try {
    objects::ObjectRegistry reg(objects::ObjectRegistry::defaultPath());
    eval::LabelStore store(reg);
    const std::string here = fs::absolute(data_->sequence().folder).lexically_normal().generic_string();
    for (const auto& s : store.sets()) {
      const auto images = store.images(s.name);
      if (std::none_of(images.begin(), images.end(), [&](const auto& i) { return i.sequence == here; })) continue;  // none of this recording
      for (const auto& a : s.annotators)
        items << QStringLiteral("Label set %1, labels of %2").arg(QString::fromStdString(s.name), QString::fromStdString(a)),
            refs.emplace_back(QString::fromStdString(s.name), QString::fromStdString(a));
    }
  } catch (const std::exception& e) {
    statusBar()->showMessage(QString::fromUtf8(e.what()), 8000);
  }
  if (items.empty()) {
    QMessageBox::information(this, QStringLiteral("Quality report"), QStringLiteral("Nothing to measure against: no ground truth and no labelled set."));
    return;
  }
  bool ok = false;
  const QString pick = QInputDialog::getItem(this, QStringLiteral("Quality report"), QStringLiteral("Measure the annotation against:"), items, 0, false, &ok);
  if (!ok) return;
  const auto& ref = refs[static_cast<std::size_t>(items.indexOf(pick))];
  runQualityReport(ref.first, ref.second);
}

void MainWindow::runQualityReport(const QString& set, const QString& annotator) {
  if (!data_) return;
  auto data = data_;
  const fs::path registry = objects::ObjectRegistry::defaultPath();
  const std::string s = set.toStdString(), a = annotator.toStdString();
  // evaluateSequence reads every stage's files and renders masks: seconds on a long recording.
  QPointer<QProgressDialog> progress = new QProgressDialog(QStringLiteral("Measuring the annotation..."), QStringLiteral("Hide"), 0, 0, this);
  progress->setMinimumDuration(500);
  progress->setAttribute(Qt::WA_DeleteOnClose);
  auto* watcher = new QFutureWatcher<std::pair<std::optional<eval::SequenceEvaluation>, QString>>(this);
  connect(watcher, &QFutureWatcherBase::finished, this, [this, watcher, progress, data] {
    if (progress) progress->close();
    auto [evaluation, error] = watcher->result();
    watcher->deleteLater();
    if (data != data_) return;  // another recording is open now
    if (!evaluation) {
      QMessageBox::warning(this, QStringLiteral("Quality report"), error);
      emit qualityReportReady(false);
      return;
    }
    std::vector<std::string> serials;
    for (const auto& c : data->sequence().realsense) serials.push_back(c.serial);
    qualityView_->setEvaluation(*evaluation, std::move(serials));
    qualityDock_->show();
    qualityDock_->raise();
    emit qualityReportReady(true);
  });
  watcher->setFuture(QtConcurrent::run([data, registry, s, a]() -> std::pair<std::optional<eval::SequenceEvaluation>, QString> {
    try {
      const auto& seq = data->sequence();
      eval::EvalOptions o;
      o.root = seq.folder;
      o.registry = registry;
      QTemporaryDir tmp;
      if (!s.empty()) {
        // The label set goes through the documented --labels JSON, as `hocap eval` reads it.
        objects::ObjectRegistry reg(registry);
        const auto json = eval::LabelStore(reg).exportJson(s, seq, a, eval::sequenceKeypoints(seq, registry));
        o.labels = fs::path(tmp.path().toStdString()) / "labels.json";
        // Checked and whole, unlike a bare ofstream: a full disk is said, not read as no labels.
        io::writeFileAtomic(o.labels, json.dump(), io::FileSync::Later);
      }
      auto evaluation = eval::evaluateSequence(seq, o);
      if (!s.empty()) evaluation.reference = "label set " + s + ", " + a + "'s labels";
      return {std::move(evaluation), {}};
    } catch (const std::exception& e) {
      return {std::nullopt, QString::fromUtf8(e.what())};
    }
  }));
}

}  // namespace hocap::studio
