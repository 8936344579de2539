#pragma once
// The annotation-quality report in the review window (Validation > Quality report): what to
// measure against (the ground truth, or an annotator's labels of a label set that holds images
// of this recording), the measurement off the UI thread, and the dock that shows it.
#include <QDockWidget>
#include <memory>

#include "review/review_data.h"

namespace hocap::views {
class QualityReportView;
}

namespace hocap::studio {

class QualityReportDock : public QDockWidget {
  Q_OBJECT
 public:
  explicit QualityReportDock(QWidget* parent);

  views::QualityReportView* view() const { return view_; }
  // The recording reports are made of; another one drops a report still being measured.
  void setRecording(std::shared_ptr<const review::ReviewData> recording) { data_ = std::move(recording); }

  void choose();  // asks what to measure against, then run()
  // Against label set `set` by `annotator` (empty: the ground truth), in the background;
  // ready follows, and the dock shows itself with the report.
  void run(const QString& set, const QString& annotator);

 signals:
  void ready(bool ok);
  void message(const QString& text);

 private:
  views::QualityReportView* view_;
  std::shared_ptr<const review::ReviewData> data_;
};

}  // namespace hocap::studio
