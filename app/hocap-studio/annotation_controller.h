#pragma once
// The annotation workflow on top of the review window: prompt clicks in any feed with the mask
// previewed at once, a brush and an eraser for masks, hand joints dragged in a feed, an
// object's pose nudged with keys, left and right swapped for a range, the pipeline re-run on a
// range, all through one StudioSession (core), so every edit is a file of the contracts, an
// undo step, and survives a crash. Wiring and drawing only: the edits are the session's.
#include <QImage>
#include <QObject>
#include <QPointF>
#include <QTimer>
#include <functional>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <set>

#include "pipeline/frame_range.h"
#include "review/prompt_preview.h"
#include "review/review_data.h"
#include "review/studio_session.h"

namespace hocap::views {
class CameraGrid;
}

namespace hocap::studio {

class AnnotationController : public QObject {
  Q_OBJECT
 public:
  enum class Mode { Review, Prompt, Brush, Erase, Joints };

  explicit AnnotationController(views::CameraGrid* grid, QObject* parent = nullptr);
  ~AnnotationController() override;

  // A newly opened sequence: its session opens (prompts, fixes, undo history, review state).
  void setData(std::shared_ptr<const review::ReviewData> data);
  // The same sequence read again after a run or an undo: the session and the mode stay.
  void refreshData(std::shared_ptr<const review::ReviewData> data);
  review::StudioSession* session() const { return session_.get(); }

  Mode mode() const { return mode_; }
  int object() const { return object_; }  // index into the sequence's objects
  int hand() const { return hand_; }      // 0 right, 1 left: the side joint drags move
  int frame() const { return frame_; }
  // The last preview's masks, per RealSense view (empty before one is made).
  const review::PromptPreview& preview() const { return preview_; }
  bool previewPending() const { return previewRunning_ || previewAgain_; }
  // A hand's 21 joints as shown at a frame (the fitted hand, with the held joints where fixed).
  std::array<std::optional<Eigen::Vector3d>, 21> handJointsAt(int side, int frame) const { return handJoints(side, frame); }

  // Milliseconds between autosaves of the review state (30 s by default).
  void setAutosaveInterval(int ms);
  int autosaveInterval() const { return autosave_.interval(); }

 public slots:
  void setMode(Mode mode);
  void setObject(int k);
  void setHand(int side);
  void onFrameShown(int frame);
  void undo();
  void redo();
  void autosaveNow();
  // While a run reads the files, edits are refused (and said so).
  void setBusy(bool on);
  // The current object is not in the scene over [begin, end) (or is again, with remove).
  void markAbsent(int begin, int end, bool remove = false);
  void swapHands(int begin, int end);
  // The current object's pose on the current frame moved by (dx, dy, dz) metres and turned by
  // `degrees` about the world z axis, held from now on (the first nudge starts from the
  // result shown).
  void nudgeObject(double dx, double dy, double dz, double degrees);
  void releaseHeld();  // the current object's and hand's fixes on this frame removed

 signals:
  void modeChanged(Mode mode);
  void objectChanged(int k);
  void previewReady(int frame);
  // Files of the sequence changed (undo, redo, a painted mask): `results` when stage results
  // did, so the window reads the sequence again; otherwise redrawing the feeds is enough.
  void filesChanged(bool results);
  void historyChanged();
  void message(const QString& text);

 private:
  void onPressed(int view, QPointF at, Qt::MouseButton button, Qt::KeyboardModifiers modifiers);
  void onMoved(int view, QPointF at, Qt::MouseButtons buttons);
  void onReleased(int view, QPointF at, Qt::MouseButton button);
  void onDoubleClicked(int view, QPointF at);
  void connectTiles();
  bool editable();
  bool tryEdit(const std::function<void()>& edit);
  void step(bool forward);
  bool editPrompts(const std::string& description, const std::function<void(pipeline::PromptSet&)>& change);
  bool editConstraints(const std::string& description, const std::function<void(pipeline::Constraints&)>& change);
  void requestPreview();
  void refreshOverlays();  // drawOverlays() behind the GUI's catch
  void drawOverlays();
  QImage overlayFor(int view) const;
  std::string serial(int view) const;
  bool isRealSense(int view) const;
  Eigen::Vector2d toPixels(int view, QPointF at) const;
  std::filesystem::path maskFile(int view, int frame) const;
  void paintAt(int view, QPointF at);
  std::optional<Eigen::Isometry3d> shownObjectPose(int k, int frame) const;
  std::array<std::optional<Eigen::Vector3d>, 21> handJoints(int side, int frame) const;

  views::CameraGrid* grid_;
  std::shared_ptr<const review::ReviewData> data_;
  std::unique_ptr<review::StudioSession> session_;
  std::vector<double> radii_;
  Mode mode_ = Mode::Review;
  int object_ = 0;
  int hand_ = 0;
  int frame_ = 0;

  review::PromptPreview preview_;
  bool previewRunning_ = false, previewAgain_ = false;
  int previewSerial_ = 0;

  // A click being dragged: (object id, index) of the prompt point.
  std::optional<std::pair<std::string, int>> dragging_;
  int dragView_ = -1;
  // A brush or eraser stroke: the mask being painted, committed as one step on release.
  cv::Mat stroke_;
  int strokeView_ = -1;
  // A hand joint being dragged: its index and where it is now.
  int dragJoint_ = -1;
  QPointF jointAt_;
  double brushRadius_ = 0.02;  // of the image width

  QTimer autosave_;
  bool busy_ = false;
  mutable std::map<int, QImage> maskOverlays_;  // per feed, of maskOverlaysFrame_ (a cache)
  std::set<QObject*> connectedTiles_;  // tiles whose pointer signals reach this controller
  int maskOverlaysFrame_ = -1, maskOverlaysObject_ = -1;
};

}  // namespace hocap::studio
