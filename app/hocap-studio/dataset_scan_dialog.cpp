#include "dataset_scan_dialog.h"

#include <QDesktopServices>
#include <QFileDialog>
#include <QFutureWatcher>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QPointer>
#include <QProgressBar>
#include <QPushButton>
#include <QTableWidget>
#include <QUrl>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrent>

#include "qa/qa_report.h"

namespace hocap::studio {

namespace {
enum Column { kRank, kScore, kRecording, kFindings, kWorst, kColumns };
}

DatasetScanDialog::DatasetScanDialog(QWidget* parent) : QDialog(parent) {
  setWindowTitle(QStringLiteral("Scan dataset"));
  setObjectName(QStringLiteral("datasetScanDialog"));
  resize(900, 520);
  auto* layout = new QVBoxLayout(this);
  auto* row = new QHBoxLayout;
  folder_ = new QLineEdit;
  folder_->setPlaceholderText(QStringLiteral("A dataset root, or any folder holding recordings"));
  auto* browse = new QPushButton(QStringLiteral("Browse..."));
  scanButton_ = new QPushButton(QStringLiteral("Scan"));
  cancelButton_ = new QPushButton(QStringLiteral("Cancel"));
  cancelButton_->setEnabled(false);
  row->addWidget(folder_, 1);
  row->addWidget(browse);
  row->addWidget(scanButton_);
  row->addWidget(cancelButton_);
  layout->addLayout(row);
  bar_ = new QProgressBar;
  bar_->setRange(0, 1);
  bar_->setValue(0);
  state_ = new QLabel(QStringLiteral("Choose a folder and Scan: every recording under it is checked without ground truth."));
  layout->addWidget(bar_);
  layout->addWidget(state_);
  table_ = new QTableWidget(0, kColumns);
  table_->setHorizontalHeaderLabels({QStringLiteral("#"), QStringLiteral("score"), QStringLiteral("recording"), QStringLiteral("findings"),
                                     QStringLiteral("worst finding")});
  table_->horizontalHeader()->setStretchLastSection(true);
  table_->verticalHeader()->hide();
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->setToolTip(QStringLiteral("Double-click: open the recording at its worst finding"));
  layout->addWidget(table_, 1);
  auto* bottom = new QHBoxLayout;
  reportButton_ = new QPushButton(QStringLiteral("Write report..."));
  reportButton_->setEnabled(false);
  auto* close = new QPushButton(QStringLiteral("Close"));
  bottom->addStretch(1);
  bottom->addWidget(reportButton_);
  bottom->addWidget(close);
  layout->addLayout(bottom);

  connect(browse, &QPushButton::clicked, this, [this] {
    const QString dir = QFileDialog::getExistingDirectory(this, QStringLiteral("Dataset folder"), folder_->text());
    if (!dir.isEmpty()) folder_->setText(dir);
  });
  connect(scanButton_, &QPushButton::clicked, this, &DatasetScanDialog::scan);
  connect(cancelButton_, &QPushButton::clicked, this, &DatasetScanDialog::cancel);
  connect(reportButton_, &QPushButton::clicked, this, &DatasetScanDialog::writeReport);
  connect(close, &QPushButton::clicked, this, &QDialog::hide);
  connect(table_, &QTableWidget::cellDoubleClicked, this, [this](int r, int) {
    if (r < 0 || r >= static_cast<int>(result_.recordings.size())) return;
    const auto& rec = result_.recordings[static_cast<std::size_t>(r)];
    const int frame = rec.findings.empty() ? 0 : std::max(0, rec.findings.front().frames.begin);
    emit openRequested(QString::fromStdString(rec.path.string()), frame);
  });
}

DatasetScanDialog::~DatasetScanDialog() { cancel(); }

void DatasetScanDialog::setFolder(const QString& folder) { folder_->setText(folder); }

QString DatasetScanDialog::stateText() const { return state_->text(); }

void DatasetScanDialog::scan() {
  if (cancel_) return;
  const std::filesystem::path root = folder_->text().toStdString();
  const auto folders = qa::findRecordings({root});
  if (folders.empty()) {
    state_->setText(QStringLiteral("No recording (a folder with meta.yaml) under %1").arg(folder_->text()));
    return;
  }
  cancel_ = std::make_shared<std::atomic<bool>>(false);
  const auto cancel = cancel_;
  scanButton_->setEnabled(false);
  cancelButton_->setEnabled(true);
  reportButton_->setEnabled(false);
  bar_->setRange(0, static_cast<int>(folders.size()));
  bar_->setValue(0);
  state_->setText(QStringLiteral("Scanning %1 recordings...").arg(folders.size()));
  QPointer<DatasetScanDialog> self(this);
  auto* watcher = new QFutureWatcher<qa::ScanResult>(this);
  connect(watcher, &QFutureWatcherBase::finished, this, [this, watcher, cancel] {
    result_ = watcher->result();
    watcher->deleteLater();
    cancel_.reset();
    scanButton_->setEnabled(true);
    cancelButton_->setEnabled(false);
    reportButton_->setEnabled(!result_.recordings.empty());
    list();
    const bool complete = !cancel->load();
    state_->setText(QStringLiteral("%1 recordings%2: %3 scanned, %4 unchanged since their last scan")
                        .arg(result_.recordings.size())
                        .arg(complete ? QString() : QStringLiteral(" (cancelled: the rest not scanned)"))
                        .arg(result_.scanned)
                        .arg(result_.reused));
    emit scanFinished(complete);
  });
  watcher->setFuture(QtConcurrent::run([folders, cancel, self]() {
    qa::ScanOptions o;
    o.cancel = cancel.get();
    // From the scanning threads: the dialog updates itself on the UI thread, if it still exists.
    o.progress = [self](int done, int total) {
      QMetaObject::invokeMethod(qApp, [self, done, total] {
        if (self) self->progress(done, total);
      }, Qt::QueuedConnection);
    };
    try {
      return qa::scanRecordings(folders, o);
    } catch (const std::exception&) {
      return qa::ScanResult{};
    }
  }));
}

void DatasetScanDialog::cancel() {
  if (cancel_) cancel_->store(true);
}

void DatasetScanDialog::progress(int done, int total) {
  if (!cancel_) return;
  bar_->setRange(0, total);
  bar_->setValue(done);
  state_->setText(QStringLiteral("Scanning: %1 of %2 recordings").arg(done).arg(total));
}

void DatasetScanDialog::list() {
  const auto& recs = result_.recordings;
  table_->setRowCount(static_cast<int>(recs.size()));
  for (int r = 0; r < table_->rowCount(); ++r) {
    const auto& rec = recs[static_cast<std::size_t>(r)];
    const auto set = [&](int col, const QString& text) { table_->setItem(r, col, new QTableWidgetItem(text)); };
    set(kRank, QString::number(r + 1));
    set(kScore, QString::number(rec.score(), 'f', 1));
    set(kRecording, QString::fromStdString(rec.path.string()));
    set(kFindings, QString::number(rec.findings.size()));
    if (rec.findings.empty()) {
      set(kWorst, QStringLiteral("none"));
    } else {
      const auto& f = rec.findings.front();
      set(kWorst, QString::fromStdString(f.kind + " " + f.track + " frames " + f.frames.text() + ": " + f.detail));
    }
  }
  table_->resizeColumnsToContents();
}

void DatasetScanDialog::writeReport() {
  const QString dir = QFileDialog::getExistingDirectory(this, QStringLiteral("Write the report into"));
  if (dir.isEmpty() || cancel_) return;
  // Thumbnails render the worst frames of every recording: seconds, off the UI thread.
  reportButton_->setEnabled(false);
  scanButton_->setEnabled(false);
  bar_->setRange(0, 0);
  state_->setText(QStringLiteral("Writing the report..."));
  auto* watcher = new QFutureWatcher<QString>(this);
  connect(watcher, &QFutureWatcherBase::finished, this, [this, watcher, dir] {
    const QString error = watcher->result();
    watcher->deleteLater();
    bar_->setRange(0, 1);
    bar_->setValue(1);
    reportButton_->setEnabled(true);
    scanButton_->setEnabled(true);
    if (!error.isEmpty()) {
      state_->setText(error);
      QMessageBox::warning(this, QStringLiteral("Scan dataset"), error);
      return;
    }
    state_->setText(QStringLiteral("Report written: %1/index.html").arg(dir));
    QDesktopServices::openUrl(QUrl::fromLocalFile(dir + QStringLiteral("/index.html")));
  });
  watcher->setFuture(QtConcurrent::run([result = result_, dir]() -> QString {
    try {
      qa::writeReport(dir.toStdString(), result);
      return {};
    } catch (const std::exception& e) {
      return QString::fromUtf8(e.what());
    }
  }));
}

}  // namespace hocap::studio
