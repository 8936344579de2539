#pragma once
// The pipeline panel (a dock's content): the stages in order with their state, progress, elapsed
// and remaining time; the stages' parameters; Run all / Run from the selected stage / Run on the
// range chosen on the timeline; Cancel; the run's log. The run happens on a PipelineJob's
// thread; a ~10 Hz timer copies its snapshot into the widgets, so the UI thread never waits on a
// stage and the GUI runs exactly what `hocap run` runs.
#include <QWidget>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pipeline/pipeline_job.h"
#include "pipeline/run_request.h"

class QCheckBox;
class QComboBox;
class QLabel;
class QSpinBox;
class QPlainTextEdit;
class QPushButton;
class QTimer;
class QTreeWidget;
class QFormLayout;

namespace hocap::io {
struct Sequence;
}

namespace hocap::views {

class PipelinePanel : public QWidget {
  Q_OBJECT
 public:
  explicit PipelinePanel(QWidget* parent = nullptr);
  ~PipelinePanel() override;  // cancels a running job and waits for it (under a second)

  // The sequence runs read (it must outlive the panel's runs) and where outputs go (its folder,
  // or a workspace). nullptr: nothing to run.
  void setSequence(const io::Sequence* sequence, const std::filesystem::path& root);
  void setManoDir(const std::filesystem::path& dir);
  void setCacheDir(const std::filesystem::path& dir);  // default pipeline::defaultCacheDir()
  // What every run of the panel is asked besides its stages and frames: workers, registry,
  // masks, detection and overwrite flags, threads, parameters (`hocap-studio --worker ...` fills
  // it as `hocap run` takes the same options). The form's fields show and edit it.
  void setRunSettings(const pipeline::RunRequest& request);
  // The settings as they stand, the form's parameters and flags included.
  pipeline::RunRequest runSettings() const;

  // The checked stages, in pipeline order; the selected (current) row's stage, "" if none.
  std::vector<std::string> checkedStages() const;
  std::string selectedStage() const;
  void setStageChecked(const std::string& stage, bool on);
  void selectStage(const std::string& stage);
  // The parameter fields' values that differ from the defaults, {"<stage>": {"<key>": value}}.
  nlohmann::json params() const;
  void setParam(const std::string& stage, const std::string& key, const nlohmann::json& value);
  bool hasRange() const { return rangeEnd_ > rangeBegin_; }
  bool isRunning() const;
  const pipeline::PipelineJob* job() const { return job_.get(); }  // the last run's, or nullptr

 public slots:
  void setRange(int begin, int end);  // from the timeline's selection, half-open
  void clearRange();
  void runAll();           // the checked stages on every frame
  void runFromSelected();  // the selected stage and the checked ones after it, every frame
  void runOnRange();       // the checked stages on the range
  void cancel();
  // These stages (whatever is checked) on [begin, end): the window's "re-optimise around this frame".
  void runStages(const std::vector<std::string>& stages, int begin, int end);
  void resetParams();

 signals:
  void jobStarted();
  // Emitted just before the run's thread starts (direct connections only).
  void aboutToRun(const std::vector<std::string>& stages, int begin, int end);
  void stageFinished(const QString& stage, bool ok);
  void jobFinished(bool ok, bool cancelled);

 private:
  void buildStageRows();
  void buildParamFields(QFormLayout* form);
  QWidget* buildSettingsBox();
  void showSettings();
  void start(const std::vector<std::string>& stages, pipeline::FrameRange frames);
  void poll();
  void updateButtons();
  void updateRangeLabel();
  void appendLog(const QString& line);

  const io::Sequence* sequence_ = nullptr;
  std::filesystem::path root_;
  pipeline::RunRequest settings_;  // stages, frames and params of it unused: the panel's own
  int rangeBegin_ = 0, rangeEnd_ = 0;
  std::unique_ptr<pipeline::PipelineJob> job_;
  std::vector<pipeline::StageState> lastStates_;  // of the job's stages, at the last poll
  std::size_t logShown_ = 0;                      // job log lines already in the pane
  bool reportedEnd_ = true;

  QLabel* title_ = nullptr;
  QTreeWidget* stages_ = nullptr;
  QWidget* paramsBox_ = nullptr;
  QComboBox* masks_ = nullptr;
  QCheckBox* redetect_ = nullptr;
  QCheckBox* overwrite_ = nullptr;
  QSpinBox* handWindow_ = nullptr;
  QLabel* workers_ = nullptr;
  QLabel* range_ = nullptr;
  QPushButton* runAll_ = nullptr;
  QPushButton* runFrom_ = nullptr;
  QPushButton* runRange_ = nullptr;
  QPushButton* cancel_ = nullptr;
  QPushButton* reset_ = nullptr;
  QPlainTextEdit* log_ = nullptr;
  QTimer* poll_ = nullptr;
};

}  // namespace hocap::views
