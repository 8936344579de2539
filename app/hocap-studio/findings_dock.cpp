#include "findings_dock.h"

#include <QFutureWatcher>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QProgressBar>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrent>

#include "qa/dataset_scan.h"
#include "qa/scan_cache.h"
#include "review/qa_marks.h"

namespace hocap::studio {
namespace fs = std::filesystem;

namespace {

struct Loaded {
  std::optional<qa::RecordingFindings> findings;
  QString state;
};

enum Column { kKind, kTrack, kView, kFrames, kScore, kDetail, kColumns };

}  // namespace

FindingsDock::FindingsDock(QWidget* parent) : QDockWidget(QStringLiteral("QA findings"), parent) {
  setObjectName(QStringLiteral("findingsDock"));
  auto* body = new QWidget;
  auto* layout = new QVBoxLayout(body);
  layout->setContentsMargins(4, 4, 4, 4);
  auto* bar = new QHBoxLayout;
  state_ = new QLabel(QStringLiteral("No recording open"));
  state_->setWordWrap(true);
  busy_ = new QProgressBar;
  busy_->setRange(0, 0);  // a recording's frames are not counted: busy, with Cancel
  busy_->setMaximumWidth(120);
  busy_->hide();
  scanButton_ = new QPushButton(QStringLiteral("Scan"));
  scanButton_->setToolTip(QStringLiteral("Scan this recording for faults without ground truth (hocap qa)"));
  cancelButton_ = new QPushButton(QStringLiteral("Cancel"));
  cancelButton_->hide();
  bar->addWidget(state_, 1);
  bar->addWidget(busy_);
  bar->addWidget(scanButton_);
  bar->addWidget(cancelButton_);
  layout->addLayout(bar);
  table_ = new QTableWidget(0, kColumns);
  table_->setHorizontalHeaderLabels({QStringLiteral("kind"), QStringLiteral("track"), QStringLiteral("view"), QStringLiteral("frames"),
                                     QStringLiteral("score"), QStringLiteral("detail")});
  table_->horizontalHeader()->setStretchLastSection(true);
  table_->verticalHeader()->hide();
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->setSelectionMode(QAbstractItemView::SingleSelection);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  layout->addWidget(table_);
  setWidget(body);
  scanButton_->setEnabled(false);
  connect(scanButton_, &QPushButton::clicked, this, &FindingsDock::scan);
  connect(cancelButton_, &QPushButton::clicked, this, &FindingsDock::cancel);
  connect(table_, &QTableWidget::cellDoubleClicked, this, [this](int row, int) { activate(row); });
}

FindingsDock::~FindingsDock() { cancel(); }

QString FindingsDock::stateText() const { return state_->text(); }

void FindingsDock::setRecording(const fs::path& folder, int numFrames) {
  cancel();
  folder_ = folder;
  frames_ = numFrames;
  const int generation = ++generation_;
  scanButton_->setEnabled(true);
  list(qa::RecordingFindings{}, QStringLiteral("Reading the last scan..."));
  auto* watcher = new QFutureWatcher<Loaded>(this);
  connect(watcher, &QFutureWatcherBase::finished, this, [this, watcher, generation] {
    auto loaded = watcher->result();
    watcher->deleteLater();
    if (generation != generation_) return;
    list(loaded.findings ? std::move(*loaded.findings) : qa::RecordingFindings{}, loaded.state);
  });
  watcher->setFuture(QtConcurrent::run([folder]() -> Loaded {
    std::string made;
    if (auto last = qa::readLastScan(folder, &made)) {
      const auto n = last->recording.findings.size();
      // Kept on screen after a run changed the files: the reviewer still sees where they were.
      const QString state = made == qa::recordingFingerprint(folder) ? QStringLiteral("%1 findings from the last scan").arg(n)
                                                                      : QStringLiteral("%1 findings from the last scan; files changed since: Scan again").arg(n);
      return {std::move(last->recording), state};
    }
    return {std::nullopt, QStringLiteral("Not scanned yet: Scan finds faults without ground truth")};
  }));
}

void FindingsDock::scan() {
  if (folder_.empty() || cancel_) return;
  cancel_ = std::make_shared<std::atomic<bool>>(false);
  const auto cancel = cancel_;
  const int generation = generation_;
  busy_->show();
  cancelButton_->show();
  scanButton_->setEnabled(false);
  state_->setText(QStringLiteral("Scanning..."));
  // The findings, or why there are none (a cancel, or an error the scan did not expect).
  using Scanned = std::pair<std::optional<qa::RecordingFindings>, QString>;
  auto* watcher = new QFutureWatcher<Scanned>(this);
  connect(watcher, &QFutureWatcherBase::finished, this, [this, watcher, generation, cancel] {
    auto [result, error] = watcher->result();
    watcher->deleteLater();
    if (cancel_ == cancel) cancel_.reset();
    busy_->hide();
    cancelButton_->hide();
    scanButton_->setEnabled(!folder_.empty());
    if (generation != generation_) return;
    if (!result) {
      state_->setText(cancel->load() ? QStringLiteral("Scan cancelled: the findings shown are the earlier ones") : QStringLiteral("The scan failed: ") + error);
      emit scanFinished(false);
      return;
    }
    const auto n = result->findings.size();
    list(std::move(*result), QStringLiteral("%1 findings, scanned now").arg(n));
    emit scanFinished(true);
  });
  const fs::path folder = folder_;
  watcher->setFuture(QtConcurrent::run([folder, cancel]() -> Scanned {
    qa::ScanOptions o;
    o.reuse = false;
    o.cancel = cancel.get();
    try {
      auto r = qa::scanRecordings({folder}, o);
      if (cancel->load() || r.recordings.empty()) return {std::nullopt, QStringLiteral("nothing scanned")};
      return {std::move(r.recordings.front()), {}};
    } catch (const std::exception& e) {
      return {std::nullopt, QString::fromUtf8(e.what())};
    }
  }));
}

void FindingsDock::cancel() {
  if (cancel_) cancel_->store(true);
}

void FindingsDock::list(qa::RecordingFindings findings, const QString& state) {
  findings_ = std::move(findings);
  if (findings_.frames <= 0) findings_.frames = frames_;
  current_ = -1;
  state_->setText(state);
  table_->setRowCount(static_cast<int>(findings_.findings.size()));
  for (int row = 0; row < table_->rowCount(); ++row) {
    const auto& f = findings_.findings[static_cast<std::size_t>(row)];
    const auto item = [&](int col, const QString& text) {
      auto* it = new QTableWidgetItem(text);
      it->setToolTip(QString::fromStdString(f.detail));
      table_->setItem(row, col, it);
    };
    item(kKind, QString::fromStdString(f.kind));
    item(kTrack, QString::fromStdString(f.track));
    item(kView, QString::fromStdString(f.serial));
    item(kFrames, QString::fromStdString(f.frames.text()));
    item(kScore, QString::number(f.score, 'f', 1));
    item(kDetail, QString::fromStdString(f.detail));
  }
  table_->resizeColumnsToContents();
  emit findingsChanged();
}

void FindingsDock::activate(int row) {
  if (row < 0 || row >= static_cast<int>(findings_.findings.size())) return;
  current_ = row;
  table_->selectRow(row);
  const auto& f = findings_.findings[static_cast<std::size_t>(row)];
  emit frameRequested(std::max(0, f.frames.begin), QString::fromStdString(f.serial));
}

void FindingsDock::next(int frame) { activate(review::nextFinding(findings_.findings, frame, current_)); }

}  // namespace hocap::studio
