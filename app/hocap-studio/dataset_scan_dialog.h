#pragma once
// File > Scan dataset: the quality scan (hocap qa) over every recording under a folder, off the
// UI thread with progress and Cancel, then the recordings ranked worst first; double-click opens
// one at its worst finding. Recordings unchanged since their last scan are not scanned again,
// and "Write report..." writes the same report as `hocap qa --report`.
#include <QDialog>
#include <atomic>
#include <memory>

#include "qa/dataset_scan.h"

class QLabel;
class QLineEdit;
class QProgressBar;
class QPushButton;
class QTableWidget;

namespace hocap::studio {

class DatasetScanDialog : public QDialog {
  Q_OBJECT
 public:
  explicit DatasetScanDialog(QWidget* parent);
  ~DatasetScanDialog() override;

  void setFolder(const QString& folder);
  bool isScanning() const { return static_cast<bool>(cancel_); }
  const qa::ScanResult& result() const { return result_; }
  QTableWidget* table() const { return table_; }
  QString stateText() const;

 public slots:
  void scan();
  void cancel();

 signals:
  void openRequested(const QString& recording, int frame);
  void scanFinished(bool complete);

 private:
  void progress(int done, int total);
  void list();
  void writeReport();

  qa::ScanResult result_;
  std::shared_ptr<std::atomic<bool>> cancel_;
  QLineEdit* folder_ = nullptr;
  QLabel* state_ = nullptr;
  QProgressBar* bar_ = nullptr;
  QPushButton* scanButton_ = nullptr;
  QPushButton* cancelButton_ = nullptr;
  QPushButton* reportButton_ = nullptr;
  QTableWidget* table_ = nullptr;
};

}  // namespace hocap::studio
