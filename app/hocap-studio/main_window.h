#pragma once
// The review window: the camera grid and the 3D view side by side for the frame under the
// cursor, the timeline with every stage's quality below, the problems of the recording in a
// dock. Wiring only: the data is core's (ReviewData), decoding is the prefetcher's and the
// scene feeder's, on their own threads; this class decides which frame is shown.
#include <QElapsedTimer>
#include <QMainWindow>
#include <QTimer>
#include <memory>
#include <optional>

#include "io/problem.h"
#include "playback_clock.h"
#include "review/quality_tracks.h"
#include "review/review_data.h"
#include "review/scene_builder.h"
#include "review/scene_frame.h"
#include "review/view_frame.h"

class QAction;
class QActionGroup;
class QComboBox;
class QDockWidget;
class QToolBar;
class QLabel;
class QMenu;
class QSplitter;

namespace hocap::views {
class CameraGrid;
class FramePrefetcher;
class PipelinePanel;
class ProblemTableModel;
class QualityReportView;
class SceneView;
class Timeline;
}  // namespace hocap::views

namespace hocap::studio {

class AnnotationController;
class DatasetScanDialog;
class FindingsDock;
class ImportBagDialog;
class KeypointPicking;
class QualityReportDock;
class RunRecorder;
class SceneFeeder;

// What opening a sequence produces off the UI thread.
struct OpenedSequence {
  QString folder;
  std::shared_ptr<const review::ReviewData> data;
  review::SceneSetup setup;
  review::QualityTracks quality;
  io::Problems problems;
};

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  // restoreLayout false: the default layout whatever the settings say (screenshots, benchmarks).
  explicit MainWindow(QWidget* parent = nullptr, bool restoreLayout = true);
  ~MainWindow() override;

  void openSequence(const QString& folder);  // in the background; sequenceOpened or openFailed follow
  void openDemo();                           // makes the demo on first use, with a progress dialog
  // File > Import ROS bag: one dialog per window, kept between uses; its result opens here.
  ImportBagDialog* showImportBag();
  // File > Scan dataset: one dialog per window, kept between uses (main_window_qa.cpp).
  DatasetScanDialog* showDatasetScan();
  FindingsDock* findingsDock() const { return findingsDock_; }

  bool isLoaded() const { return static_cast<bool>(data_); }
  std::shared_ptr<const review::ReviewData> data() const { return data_; }
  int currentFrame() const { return shown_; }
  int numFrames() const;
  bool isPlaying() const { return playing_; }
  const io::Problems& problems() const { return problems_; }
  views::CameraGrid* grid() const { return grid_; }
  views::SceneView* scene() const { return scene_; }
  views::Timeline* timeline() const { return timeline_; }
  views::FramePrefetcher* prefetcher() const { return prefetcher_; }
  AnnotationController* annotation() const { return annotation_; }
  views::PipelinePanel* pipelinePanel() const { return pipelinePanel_; }
  views::QualityReportView* qualityReport() const;
  const review::QualityTracks& quality() const { return quality_; }  // of the recording shown
  QAction* pickKeypointsAction() const { return pickAction_; }
  // The quality report against label set `set` by `annotator` (empty: the ground truth), in
  // the background; qualityReportReady follows.
  void runQualityReport(const QString& set, const QString& annotator);
  // The range dragged on the timeline, [begin, end); empty when none.
  std::pair<int, int> selection() const { return selection_; }
  // Reads the sequence again (after a run or an undo), staying on the frame shown.
  void reloadSequence();
  // The stages re-run on [frame - n, frame + n] holding the fixes made there (Ctrl+R).
  void reoptimiseAround(int frame, int n = 8);
  SceneFeeder* feeder() const { return feeder_; }
  review::Layers layers() const { return layers_; }
  void setLayers(review::Layers layers);
  // Playback loops at the end instead of stopping (the playback benchmark).
  void setLoop(bool on) { loop_ = on; }
  int stalledTicks() const { return stalls_; }
  // Milliseconds between playback ticks (1000/30 by default; 0 = as fast as frames decode).
  void setPlaybackInterval(double ms) { clock_.setInterval(ms); }

 public slots:
  void requestFrame(int frame);
  void setPlaying(bool on);
  void stepBy(int delta);

 signals:
  void sequenceOpened(const QString& folder);
  void sequenceReloaded();
  void openFailed(const QString& message);
  void frameShown(int frame);         // the grid shows `frame` in every feed
  void sceneShown(int frame);         // the 3D view rendered `frame`
  void qualityReportReady(bool ok);
  void keypointsSaved(const QString& objectId);

 protected:
  void closeEvent(QCloseEvent* event) override;

 private:
  ImportBagDialog* importBag_ = nullptr;
  void buildMenus();
  void buildAnnotation();  // main_window_annotate.cpp
  void buildValidation();  // main_window_validation.cpp
  void buildQa();          // main_window_qa.cpp
  void openRegistry();
  void adopt(OpenedSequence opened);
  // A problem found while loading or painting (views::ProblemReporter): listed once in the
  // Problems dock, which shows itself.
  void addProblem(const io::Problem& problem);
  void displayFrame(int frame);
  void onFrameReady(int frame);
  void onSceneReady(std::shared_ptr<const review::SceneFrame> scene, review::CloudDetail detail);
  void tick();
  void addRecent(const QString& folder);
  void refreshRecentMenu();
  void showShortcuts();
  void toggleLayer(review::Layer layer, bool on);
  void updateStatus();

  views::CameraGrid* grid_ = nullptr;
  views::SceneView* scene_ = nullptr;
  views::Timeline* timeline_ = nullptr;
  views::ProblemTableModel* problemModel_ = nullptr;
  QDockWidget* problemDock_ = nullptr;
  QSplitter* hsplit_ = nullptr;
  QSplitter* vsplit_ = nullptr;
  QMenu* recentMenu_ = nullptr;
  QMenu* lookMenu_ = nullptr;
  QLabel* status_ = nullptr;
  std::vector<QAction*> layerActions_;
  AnnotationController* annotation_ = nullptr;
  views::PipelinePanel* pipelinePanel_ = nullptr;
  QDockWidget* pipelineDock_ = nullptr;
  QualityReportDock* qualityDock_ = nullptr;
  FindingsDock* findingsDock_ = nullptr;
  DatasetScanDialog* datasetScan_ = nullptr;
  QAction* pickAction_ = nullptr;
  KeypointPicking* picking_ = nullptr;
  QToolBar* annotateBar_ = nullptr;
  QComboBox* objectBox_ = nullptr;
  QActionGroup* modeGroup_ = nullptr;
  QAction* undoAction_ = nullptr;
  QAction* redoAction_ = nullptr;
  std::pair<int, int> selection_{0, 0};
  bool reloading_ = false;   // the next adopt keeps frame, mode and session
  RunRecorder* runs_ = nullptr;
  review::QualityTracks quality_;

  std::shared_ptr<const review::ReviewData> data_;
  views::FramePrefetcher* prefetcher_ = nullptr;
  SceneFeeder* feeder_ = nullptr;
  io::Problems problems_;
  QString folder_;
  review::Layers layers_ = review::kMasks | review::kKeypoints | review::kMeshes;

  PlaybackClock clock_;
  bool playing_ = false;
  bool loop_ = false;
  int target_ = -1;  // the frame asked for last
  int shown_ = -1;   // the frame the grid shows
  bool stale_ = false;           // shown_ must be drawn again (layers or sizes changed)
  bool waitingForFrame_ = false;  // playback waits for the target to be decoded
  int openSerial_ = 0;            // only the latest open is adopted
  std::shared_ptr<std::atomic<bool>> demoCancel_;
  int sceneShown_ = -1;
  std::shared_ptr<const review::SceneFrame> pendingScene_;  // built while playing, shown with the next grid frame
  QElapsedTimer sceneClock_;                                // since the last 3D request
  QTimer refineTimer_;                                      // the fine cloud after resting on a frame
  int stalls_ = 0;
  QElapsedTimer fpsClock_;
  int fpsFrames_ = 0;
  double fps_ = 0;
};

}  // namespace hocap::studio
