#pragma once
// The quality scan's findings of the open recording (hocap qa, without ground truth): the
// dock lists them (kind, track, view, frames, score, detail), double-click or F goes to one,
// and the timeline shows them as strips. They come from the last scan kept in processed/qa/
// while the recording's files are unchanged; "Scan" scans it again off the UI thread, with a
// busy bar and Cancel.
#include <QDockWidget>
#include <atomic>
#include <filesystem>
#include <memory>

#include "qa/finding.h"

class QLabel;
class QProgressBar;
class QPushButton;
class QTableWidget;

namespace hocap::studio {

class FindingsDock : public QDockWidget {
  Q_OBJECT
 public:
  explicit FindingsDock(QWidget* parent);
  ~FindingsDock() override;

  // The recording shown: its last scan's findings are read in the background, if it has one
  // that its files still match.
  void setRecording(const std::filesystem::path& folder, int numFrames);
  const qa::RecordingFindings& findings() const { return findings_; }
  bool isScanning() const { return static_cast<bool>(cancel_); }
  QTableWidget* table() const { return table_; }
  QString stateText() const;

 public slots:
  void scan();    // the open recording, again
  void cancel();  // the scan running, if any; its findings are not kept
  void next(int frame);  // selects the next finding after `frame` and asks to go there (F)

 signals:
  void frameRequested(int frame, const QString& serial);  // serial empty: no particular view
  void findingsChanged();  // listed anew: the timeline's strips follow
  void scanFinished(bool ok);

 private:
  void list(qa::RecordingFindings findings, const QString& state);
  void activate(int row);

  std::filesystem::path folder_;
  int frames_ = 0;
  int generation_ = 0;  // only the latest recording's results are shown
  int current_ = -1;    // the finding last gone to
  qa::RecordingFindings findings_;
  std::shared_ptr<std::atomic<bool>> cancel_;
  QLabel* state_ = nullptr;
  QProgressBar* busy_ = nullptr;
  QPushButton* scanButton_ = nullptr;
  QPushButton* cancelButton_ = nullptr;
  QTableWidget* table_ = nullptr;
};

}  // namespace hocap::studio
