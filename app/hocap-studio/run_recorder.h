#pragma once
// What the review window does around a pipeline run: the run becomes one undo step of the
// session (begun before the run writes, kept when a stage finished), the recording it reads
// stays alive while it runs, and the quality tracks a range run started from are kept so the
// timeline can draw them under the new ones.
#include <QObject>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "review/quality_tracks.h"
#include "review/review_data.h"

namespace hocap::views {
class PipelinePanel;
}

namespace hocap::studio {

class MainWindow;

class RunRecorder : public QObject {
  Q_OBJECT
 public:
  RunRecorder(MainWindow* window, views::PipelinePanel* panel);

  // The quality before the last range run, once (the window's next reload draws it).
  std::optional<review::QualityTracks> takeQualityBefore();

 signals:
  void message(const QString& text);
  void resultsWritten();  // a stage finished: the window reads the recording again

 private:
  void starting(const std::vector<std::string>& stages, int begin, int end);
  void finished(bool ok, bool cancelled);

  MainWindow* window_;
  views::PipelinePanel* panel_;
  int token_ = -1;  // the undo step the running job will become
  std::vector<std::string> stages_;
  std::shared_ptr<const review::ReviewData> data_;  // the recording the running job reads, kept alive
  std::optional<review::QualityTracks> before_;
};

}  // namespace hocap::studio
