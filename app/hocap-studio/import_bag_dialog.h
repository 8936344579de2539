#pragma once
// File > Import ROS bag: the `hocap import-bag` of core/capture behind a form. The import runs
// off the UI thread with its progress shown; Cancel stops it at a checkpoint, and Import with
// the same fields resumes it. The synchronisation summary is shown per stream when it ends, and
// the new recording opens in the review window with one click.
#include <QDialog>
#include <QFutureWatcher>
#include <QThreadPool>
#include <atomic>
#include <memory>

#include "capture/bag_import.h"

class QCheckBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QProgressBar;
class QPushButton;
class QTableWidget;

namespace hocap::views {
class SyncOffsetPlot;
}

namespace hocap::studio {

// What one import ended with: the result, or the error text of the bag or file that failed.
struct ImportOutcome {
  capture::BagImportResult result;
  QString error;
};

class ImportBagDialog : public QDialog {
  Q_OBJECT
 public:
  explicit ImportBagDialog(QWidget* parent = nullptr);
  ~ImportBagDialog() override;

  // The form, for callers that know the paths (and the tests).
  void setPaths(const QString& bag, const QString& calibration, const QString& out);
  void startImport();
  void cancelImport();
  bool running() const;

 signals:
  void importFinished(bool ok, const QString& sequence);  // ok false: failed or cancelled
  void openRequested(const QString& sequence);

 private:
  void onProgress(int done, int total, const QString& what);
  void onFinished();
  void showSummary(const capture::BagImportResult& r);

  QLineEdit *bag_, *calibration_, *out_, *subject_, *objects_;
  QDoubleSpinBox* tolerance_;
  QCheckBox* keepGaps_;
  QProgressBar* progress_;
  QLabel* status_;
  QTableWidget* streams_;
  views::SyncOffsetPlot* plot_;
  QPushButton *import_, *cancel_, *open_;
  QString sequence_;
  std::shared_ptr<std::atomic<bool>> cancel_flag_;
  QThreadPool pool_;
  QFutureWatcher<ImportOutcome>* watcher_;
};

}  // namespace hocap::studio
