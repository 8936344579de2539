#include "import_bag_dialog.h"

#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QMetaObject>
#include <QPointer>
#include <QProgressBar>
#include <QPushButton>
#include <QSettings>
#include <QTableWidget>
#include <QVBoxLayout>
#include <QtConcurrent>

#include "capture/bag_reader.h"
#include "io/format_error.h"
#include "sync_offset_plot.h"

namespace hocap::studio {
namespace {

QWidget* pathRow(QLineEdit* edit, QWidget* parent, std::function<QString()> browse) {
  auto* row = new QWidget(parent);
  auto* h = new QHBoxLayout(row);
  h->setContentsMargins(0, 0, 0, 0);
  h->addWidget(edit, 1);
  auto* button = new QPushButton(QStringLiteral("Browse..."), row);
  QObject::connect(button, &QPushButton::clicked, row, [edit, browse] {
    const QString p = browse();
    if (!p.isEmpty()) edit->setText(p);
  });
  h->addWidget(button);
  return row;
}

QTableWidgetItem* number(double v, int decimals = 0) {
  auto* item = new QTableWidgetItem(QString::number(v, 'f', decimals));
  item->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
  return item;
}

}  // namespace

ImportBagDialog::ImportBagDialog(QWidget* parent) : QDialog(parent), watcher_(new QFutureWatcher<ImportOutcome>(this)) {
  pool_.setMaxThreadCount(1);
  setWindowTitle(QStringLiteral("Import ROS bag"));
  setObjectName(QStringLiteral("importBagDialog"));
  QSettings settings;
  auto edit = [&](const char* name, const QString& key, const QString& fallback = {}) {
    auto* e = new QLineEdit(settings.value(key, fallback).toString(), this);
    e->setObjectName(QString::fromLatin1(name));
    return e;
  };
  bag_ = edit("bag", QStringLiteral("import/bag"));
  calibration_ = edit("calibration", QStringLiteral("import/calibration"));
  out_ = edit("out", QStringLiteral("import/out"));
  subject_ = edit("subject", QStringLiteral("import/subject"), QStringLiteral("subject_1"));
  objects_ = edit("objects", QStringLiteral("import/objects"));
  objects_->setPlaceholderText(QStringLiteral("G01_1,G02_4 (meta object_ids)"));
  tolerance_ = new QDoubleSpinBox(this);
  tolerance_->setObjectName(QStringLiteral("tolerance"));
  tolerance_->setRange(0, 1000);
  tolerance_->setSuffix(QStringLiteral(" ms"));
  tolerance_->setSpecialValueText(QStringLiteral("half a frame (default)"));
  keepGaps_ = new QCheckBox(QStringLiteral("Keep frames missing a stream (gaps listed in sync.json)"), this);

  auto* form = new QFormLayout;
  form->addRow(QStringLiteral("Bag"), pathRow(bag_, this, [this] {
                 return QFileDialog::getOpenFileName(this, QStringLiteral("ROS 1 bag"), bag_->text(), QStringLiteral("ROS bags (*.bag)"));
               }));
  form->addRow(QStringLiteral("Calibration folder"), pathRow(calibration_, this, [this] {
                 return QFileDialog::getExistingDirectory(this, QStringLiteral("Rig calibration (intrinsics/, extrinsics/, mano/)"), calibration_->text());
               }));
  form->addRow(QStringLiteral("Dataset root"), pathRow(out_, this, [this] {
                 return QFileDialog::getExistingDirectory(this, QStringLiteral("Dataset root (<subject>/<date>/ goes inside)"), out_->text());
               }));
  form->addRow(QStringLiteral("Subject"), subject_);
  form->addRow(QStringLiteral("Objects"), objects_);
  form->addRow(QStringLiteral("Tolerance"), tolerance_);
  form->addRow(QString(), keepGaps_);

  progress_ = new QProgressBar(this);
  progress_->setObjectName(QStringLiteral("progress"));
  progress_->setFormat(QStringLiteral("%v/%m"));
  progress_->setValue(0);
  status_ = new QLabel(QStringLiteral("Frames are synchronised to the master camera's stamps; the HoloLens head poses are slerped to its image times."), this);
  status_->setObjectName(QStringLiteral("status"));
  status_->setWordWrap(true);
  status_->setAlignment(Qt::AlignTop | Qt::AlignLeft);
  status_->setMinimumHeight(5 * fontMetrics().lineSpacing());  // the result line and its notes
  streams_ = new QTableWidget(0, 8, this);
  streams_->setObjectName(QStringLiteral("streams"));
  streams_->setHorizontalHeaderLabels({QStringLiteral("Stream"), QStringLiteral("Messages"), QStringLiteral("Tolerance ms"), QStringLiteral("Matched"),
                                       QStringLiteral("Without match"), QStringLiteral("Reused"), QStringLiteral("Unused"), QStringLiteral("Offset mean / max ms")});
  streams_->horizontalHeader()->setSectionResizeMode(0, QHeaderView::Stretch);
  streams_->verticalHeader()->hide();
  streams_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  streams_->setMinimumHeight(200);
  streams_->verticalHeader()->setDefaultSectionSize(fontMetrics().height() + 6);
  plot_ = new views::SyncOffsetPlot(this);

  import_ = new QPushButton(QStringLiteral("Import"), this);
  import_->setObjectName(QStringLiteral("import"));
  import_->setDefault(true);
  cancel_ = new QPushButton(QStringLiteral("Cancel"), this);
  cancel_->setObjectName(QStringLiteral("cancel"));
  cancel_->setEnabled(false);
  open_ = new QPushButton(QStringLiteral("Open recording"), this);
  open_->setObjectName(QStringLiteral("open"));
  open_->setEnabled(false);
  auto* close = new QPushButton(QStringLiteral("Close"), this);
  auto* buttons = new QHBoxLayout;
  buttons->addStretch(1);
  for (auto* b : {import_, cancel_, open_, close}) buttons->addWidget(b);

  auto* layout = new QVBoxLayout(this);
  layout->addLayout(form);
  layout->addWidget(progress_);
  layout->addWidget(status_);
  layout->addWidget(streams_, 1);
  layout->addWidget(plot_);
  layout->addLayout(buttons);
  resize(980, 760);

  connect(import_, &QPushButton::clicked, this, &ImportBagDialog::startImport);
  connect(cancel_, &QPushButton::clicked, this, &ImportBagDialog::cancelImport);
  connect(open_, &QPushButton::clicked, this, [this] { emit openRequested(sequence_); });
  connect(close, &QPushButton::clicked, this, &QDialog::close);
  connect(watcher_, &QFutureWatcher<ImportOutcome>::finished, this, &ImportBagDialog::onFinished);
}

ImportBagDialog::~ImportBagDialog() {
  // Closing mid-import stops it at a checkpoint rather than abandoning a thread.
  if (running()) {
    cancelImport();
    watcher_->waitForFinished();
  }
}

void ImportBagDialog::setPaths(const QString& bag, const QString& calibration, const QString& out) {
  bag_->setText(bag);
  calibration_->setText(calibration);
  out_->setText(out);
}

bool ImportBagDialog::running() const { return watcher_->isRunning(); }

void ImportBagDialog::startImport() {
  if (running()) return;
  capture::BagImportOptions o;
  o.bag = bag_->text().trimmed().toStdString();
  o.calibration = calibration_->text().trimmed().toStdString();
  o.out = out_->text().trimmed().toStdString();
  o.subject = subject_->text().trimmed().isEmpty() ? "subject_1" : subject_->text().trimmed().toStdString();
  for (const auto& id : objects_->text().split(QLatin1Char(','), Qt::SkipEmptyParts)) o.objects.push_back(id.trimmed().toStdString());
  o.tolerance_ms = tolerance_->value();
  o.keep_gaps = keepGaps_->isChecked();
  if (o.bag.empty() || o.calibration.empty() || o.out.empty()) {
    status_->setText(QStringLiteral("Name the bag, the rig's calibration folder and the dataset root."));
    return;
  }
  QSettings settings;
  settings.setValue(QStringLiteral("import/bag"), bag_->text());
  settings.setValue(QStringLiteral("import/calibration"), calibration_->text());
  settings.setValue(QStringLiteral("import/out"), out_->text());
  settings.setValue(QStringLiteral("import/subject"), subject_->text());
  settings.setValue(QStringLiteral("import/objects"), objects_->text());
  cancel_flag_ = std::make_shared<std::atomic<bool>>(false);
  o.cancel = cancel_flag_.get();
  // Progress comes from the import's thread; the widgets are updated on the UI thread.
  QPointer<ImportBagDialog> self(this);
  o.progress = [self](int done, int total, const std::string& what) {
    QMetaObject::invokeMethod(self, [self, done, total, w = QString::fromStdString(what)] {
      if (self) self->onProgress(done, total, w);
    }, Qt::QueuedConnection);
  };
  streams_->setRowCount(0);
  open_->setEnabled(false);
  import_->setEnabled(false);
  cancel_->setEnabled(true);
  status_->setText(QStringLiteral("Opening the bag..."));
  // Its own pool: the import would otherwise hold one of the global pool's two threads for its
  // whole run, and opening the recording or the annotation tools would wait behind it.
  watcher_->setFuture(QtConcurrent::run(&pool_, [o, flag = cancel_flag_] {
    ImportOutcome out;
    try {
      out.result = capture::importBag(o);
    } catch (const std::exception& e) {
      out.error = QString::fromStdString(e.what());
    } catch (...) {
      out.error = QStringLiteral("the import failed with an unknown error");
    }
    return out;
  }));
}

void ImportBagDialog::cancelImport() {
  if (!cancel_flag_ || !running()) return;
  *cancel_flag_ = true;
  cancel_->setEnabled(false);
  status_->setText(QStringLiteral("Stopping at the next checkpoint..."));
}

void ImportBagDialog::onProgress(int done, int total, const QString& what) {
  if (!running()) return;
  progress_->setMaximum(std::max(total, 1));
  progress_->setValue(done);
  if (!cancel_flag_ || !*cancel_flag_) status_->setText(what[0].toUpper() + what.mid(1) + QStringLiteral("..."));
}

void ImportBagDialog::onFinished() {
  const ImportOutcome out = watcher_->result();
  import_->setEnabled(true);
  cancel_->setEnabled(false);
  if (!out.error.isEmpty()) {
    status_->setText(QStringLiteral("<b>Import failed:</b> ") + out.error.toHtmlEscaped());
    emit importFinished(false, {});
    return;
  }
  const auto& r = out.result;
  sequence_ = QString::fromStdString(r.sequence.string());
  showSummary(r);
  if (r.cancelled) {
    status_->setText(QStringLiteral("Stopped after %1 of %2 frames. %3 is not a recording yet; Import again to resume.")
                         .arg(r.frames_written).arg(r.num_frames).arg(sequence_));
    emit importFinished(false, sequence_);
    return;
  }
  progress_->setMaximum(std::max(r.num_frames, 1));
  progress_->setValue(r.num_frames);
  QString text = QStringLiteral("<b>%1 frames</b> at %2 fps into %3 in %4 s (%5x the bag's %6 s)%7; %8 frame sets dropped.")
                     .arg(r.num_frames)
                     .arg(r.summary.value("fps", 0.0), 0, 'f', 2)
                     .arg(sequence_.toHtmlEscaped())
                     .arg(r.seconds, 0, 'f', 1)
                     .arg(r.bag_seconds > 0 ? r.seconds / r.bag_seconds : 0.0, 0, 'f', 2)
                     .arg(r.bag_seconds, 0, 'f', 1)
                     .arg(r.resumed ? QStringLiteral(", resumed") : QString())
                     .arg(r.summary.value("dropped", 0));
  for (const auto& n : r.notes) text += QStringLiteral("<br>") + QString::fromStdString(n).toHtmlEscaped();
  status_->setText(text);
  open_->setEnabled(true);
  emit importFinished(true, sequence_);
}

void ImportBagDialog::showSummary(const capture::BagImportResult& r) {
  const auto& list = r.summary.value("streams", nlohmann::json::array());
  streams_->setRowCount(static_cast<int>(list.size()));
  int row = 0;
  for (const auto& s : list) {
    streams_->setItem(row, 0, new QTableWidgetItem(QString::fromStdString(s.value("topic", ""))));
    streams_->setItem(row, 1, number(s.value("messages", 0.0)));
    if (row == 0) streams_->setItem(row, 2, new QTableWidgetItem(QStringLiteral("master")));
    else streams_->setItem(row, 2, number(s.value("tolerance_ms", 0.0), 1));
    streams_->setItem(row, 3, number(s.value("matched", 0.0)));
    auto* missing = number(s.value("frames_without", 0.0));
    if (s.value("frames_without", 0) > 0) missing->setForeground(QColor(200, 60, 40));  // where frames were lost
    streams_->setItem(row, 4, missing);
    streams_->setItem(row, 5, number(s.value("reused", 0.0)));
    streams_->setItem(row, 6, number(s.value("unused", 0.0)));
    streams_->setItem(row, 7, new QTableWidgetItem(QStringLiteral("%1 / %2").arg(s.value("offset_mean_ms", 0.0), 0, 'f', 2).arg(s.value("offset_max_abs_ms", 0.0), 0, 'f', 2)));
    ++row;
  }
  QStringList names;
  for (const auto& s : list) names << QString::fromStdString(s.value("topic", ""));
  plot_->setOffsets(names, r.offsets_ms, list.size() > 1 ? list[1].value("tolerance_ms", 0.0) : 0.0);
  streams_->resizeColumnsToContents();
  streams_->horizontalHeader()->setSectionResizeMode(0, QHeaderView::Stretch);
}

}  // namespace hocap::studio
