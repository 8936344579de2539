#include "run_recorder.h"

#include "annotation_controller.h"
#include "main_window.h"
#include "pipeline/pipeline_job.h"
#include "pipeline_panel.h"
#include "review/studio_session.h"

namespace hocap::studio {

RunRecorder::RunRecorder(MainWindow* window, views::PipelinePanel* panel) : QObject(window), window_(window), panel_(panel) {
  connect(panel_, &views::PipelinePanel::aboutToRun, this, &RunRecorder::starting);
  connect(panel_, &views::PipelinePanel::jobFinished, this, &RunRecorder::finished);
}

std::optional<review::QualityTracks> RunRecorder::takeQualityBefore() { return std::exchange(before_, std::nullopt); }

void RunRecorder::starting(const std::vector<std::string>& stages, int begin, int end) {
  stages_ = stages;
  // The quality before a range run, drawn under the new one afterwards.
  if (end - begin < window_->numFrames()) before_ = window_->quality();
  else before_.reset();
  data_ = window_->data();
  auto* annotation = window_->annotation();
  annotation->setBusy(true);
  if (auto* s = annotation->session()) try {
      QString what = QStringLiteral("run ");
      for (std::size_t i = 0; i < stages.size(); ++i) what += (i ? QStringLiteral(",") : QString()) + QString::fromStdString(stages[i]);
      what += QStringLiteral(" %1:%2").arg(begin).arg(end);
      token_ = s->beginStageRun(stages, what.toStdString());
    } catch (const std::exception& e) {
      // The run goes on; it just cannot be undone.
      token_ = -1;
      emit message(QStringLiteral("This run will have no undo step: ") + QString::fromUtf8(e.what()));
    }
}

void RunRecorder::finished(bool ok, bool cancelled) {
  bool committed = false;
  if (const auto* job = panel_->job())
    for (const auto& st : job->snapshot().stages) committed |= st.state == pipeline::StageState::Done;
  auto* annotation = window_->annotation();
  if (auto* s = annotation->session(); s && token_ >= 0) try {
      s->finishStageRun(token_, stages_, committed);
    } catch (const std::exception& e) {
      emit message(QStringLiteral("The run's undo step was not kept: ") + QString::fromUtf8(e.what()));
    }
  token_ = -1;
  annotation->setBusy(false);
  data_.reset();
  emit annotation->historyChanged();
  emit message(ok ? QStringLiteral("Run finished") : cancelled ? QStringLiteral("Run cancelled: earlier results kept") : QStringLiteral("Run failed: see the pipeline log"));
  if (committed) emit resultsWritten();
  else before_.reset();
}

}  // namespace hocap::studio
