#pragma once
// The validation labelling view: one image of a label set at a time, large and zoomable, with
// the list of what to click in it (object keypoints with a picture of where they are on the
// mesh, hand joints by name with a hand diagram). A click places the current target and moves
// to the next; a drag moves a placed one; Space says "not visible"; Enter finishes the image
// and goes to the next unfinished one. The annotation's own points stay hidden while labelling
// (no bias) and C shows them to compare afterwards. The session (core) stores every change.
#include <QElapsedTimer>
#include <QFutureWatcher>
#include <QWidget>
#include <functional>
#include <map>
#include <optional>

#include "eval/labelling_session.h"
#include "eval/labelling_targets.h"

class QCheckBox;
class QLabel;
class QListWidget;
class QProgressBar;
class QPushButton;

namespace hocap::views {

class CameraTile;

class LabellingView : public QWidget {
  Q_OBJECT
 public:
  // Neither is owned; both outlive the view.
  LabellingView(eval::LabellingSession& session, eval::LabellingSource& source, QWidget* parent = nullptr);
  ~LabellingView() override;

  // Loads image `index` in the background; imageShown(index) follows.
  void showImage(int index);
  // The first image not finished yet (or the first image when all are).
  void resume();
  int shownIndex() const { return shown_; }
  bool loading() const { return loading_ >= 0; }
  const eval::PreparedImage* prepared() const { return prepared_ ? &*prepared_ : nullptr; }
  CameraTile* canvas() const { return canvas_; }
  QListWidget* targetList() const { return list_; }
  bool comparing() const { return compare_; }
  double secondsOnImage() const;  // with what earlier visits stored

 public slots:
  void next();            // finishes the image, then the next unfinished one
  void previous();        // the image before, finished or not, to look again or fix
  void markNotVisible();  // the current target: not to be seen in this image
  void setCompare(bool on);  // the annotation's points shown beside the labels, after labelling
  void setShowAll(bool on);  // every target offered, not only the ones the annotation shows

 signals:
  void imageShown(int index);
  void allFinished();
  void failed(const QString& message);

 private:
  void adopt(eval::PreparedImage image);
  void prefetch(int index);
  void onPressed(int view, QPointF at, Qt::MouseButton button, Qt::KeyboardModifiers modifiers);
  void onMoved(int view, QPointF at, Qt::MouseButtons buttons);
  void onReleased(int view, QPointF at, Qt::MouseButton button);
  void refresh();
  void refreshList();
  void act(const std::function<void()>& change);  // a session change; a failed write is said
  void stepTo(int index);                          // another image, this one not finished
  void updateTiming();
  QIcon iconFor(std::size_t target, int size);
  Eigen::Vector2d toPixels(QPointF at) const;
  QPointF toUnit(const Eigen::Vector2d& px) const;

  eval::LabellingSession& session_;
  eval::LabellingSource& source_;
  CameraTile* canvas_ = nullptr;
  QLabel* header_ = nullptr;
  QLabel* currentPicture_ = nullptr;
  QLabel* currentName_ = nullptr;
  QLabel* timing_ = nullptr;
  QProgressBar* progress_ = nullptr;
  QListWidget* list_ = nullptr;
  QCheckBox* compareBox_ = nullptr;
  QCheckBox* showAllBox_ = nullptr;
  QPushButton* notVisibleButton_ = nullptr;

  std::optional<eval::PreparedImage> prepared_;
  std::map<int, eval::PreparedImage> ahead_;  // prefetched
  QFutureWatcher<eval::PreparedImage>* loader_ = nullptr;
  QFutureWatcher<eval::PreparedImage>* prefetcher_ = nullptr;
  int loading_ = -1, prefetching_ = -1;
  int shown_ = -1;
  bool compare_ = false;
  std::optional<std::size_t> dragging_;
  std::optional<std::size_t> pressedOn_;  // a placed label under the press: dragged if the mouse moves
  QPointF pressAt_;                       // normalised image coordinates
  Eigen::Vector2d dragAt_{0, 0};
  QElapsedTimer clock_;
  double secondsBefore_ = 0;  // stored for the image when it was opened again
  QTimer* tick_ = nullptr;
  int placed_ = 0, offeredCount_ = 0;
  std::map<std::string, QIcon> icons_;
};

}  // namespace hocap::views
