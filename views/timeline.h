#pragma once
// The strip below the camera grid: transport buttons, a frame ruler with the cursor, and one
// heat strip per quality track (green good, red bad, hatched no value), so a reviewer sees at a
// glance where the pipeline struggled and jumps there. The strips are painted once per track
// into images when tracks or the width change; painting only scales those images, so 10,000
// frames stay fluid. Keyboard shortcuts belong to the main window, not here.
#include <QWidget>
#include <optional>

#include "review/quality_tracks.h"

class QLabel;
class QScrollBar;
class QSpinBox;
class QToolButton;

namespace hocap::views {

class TimelineCanvas;

class Timeline : public QWidget {
  Q_OBJECT
 public:
  explicit Timeline(QWidget* parent = nullptr);
  ~Timeline() override;

  void setNumFrames(int n);
  void setTracks(const review::QualityTracks& tracks);  // rebuilds the heat strips
  int frame() const;
  bool isPlaying() const;
  int numFrames() const;
  int trackRowCount() const;
  const review::QualityTracks& tracks() const { return tracks_; }

  // The painted area (ruler, strips, legend) and, in its coordinates, the rectangle over which
  // frames 0..N-1 spread left to right: frame f covers [left + f*w/N, left + (f+1)*w/N).
  QWidget* stripArea() const;
  QRect framesRect() const;
  // The hover text at `pos` of the strip area ("" over no strip).
  QString toolTipAt(const QPoint& pos) const;

  // The frames selected by a drag across the strips, [rangeBegin, rangeEnd) as `--frames A:B`.
  bool hasRange() const;
  int rangeBegin() const;
  int rangeEnd() const;

  // The tracks as they were before a re-run, drawn as a thin strip under each current track
  // (on the current track's colour scale; matched by stage, subject and metric) until cleared.
  void setComparison(const review::QualityTracks& before);
  void clearComparison();
  bool hasComparison() const { return comparison_.has_value(); }

 public slots:
  void setFrame(int f);      // moves the cursor, no frameRequested signal (the app calls it when it shows a frame)
  void setPlaying(bool on);  // updates the play button
  void stepBy(int delta);    // emits frameRequested(clamped frame + delta)
  void jumpToNextWorst();    // emits frameRequested(nextWorstFrame(...))
  void setRange(int begin, int end);  // selects frames [begin, end) without rangeSelected
  void clearRange();                  // emits rangeCleared if there was a selection

 signals:
  void frameRequested(int frame);  // click/drag on the strips or scrubber, buttons, spin box
  void playToggled(bool play);
  void rangeSelected(int begin, int end);  // a drag across the strips ended: frames [begin, end)
  void rangeCleared();                     // a click on the strips, Esc, or the clear button

 private:
  void requestFrame(int f);
  void updateTransport();
  void updateRangeLabel();

  review::QualityTracks tracks_;
  std::optional<review::QualityTracks> comparison_;
  int numFrames_ = 0;
  int frame_ = 0;
  bool playing_ = false;
  int lastWorst_ = -1;    // where "Next worst" went last: pressing again walks on from there
  int frameAtJump_ = -1;  // the cursor when it was pressed (the app may not have moved it yet)
  bool hasValues_ = false;

  QToolButton* play_ = nullptr;
  QSpinBox* spin_ = nullptr;
  QToolButton* nextWorst_ = nullptr;
  QLabel* problems_ = nullptr;
  QLabel* range_ = nullptr;
  QToolButton* clearRange_ = nullptr;
  TimelineCanvas* canvas_ = nullptr;
  QScrollBar* rowScroll_ = nullptr;
};

}  // namespace hocap::views
