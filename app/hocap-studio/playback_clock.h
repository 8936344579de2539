#pragma once
// Playback's pace. Ticks keep to absolute deadlines, as a video player does: a tick delayed by
// a 3D render is made up by the next one coming sooner, so the pace is kept on average instead
// of losing a frame per delay. After a long stall the clock restarts rather than bursting to
// catch up.
#include <QElapsedTimer>
#include <QObject>
#include <QTimer>

namespace hocap::studio {

class PlaybackClock : public QObject {
  Q_OBJECT
 public:
  explicit PlaybackClock(QObject* parent = nullptr);

  // Milliseconds between ticks; 0: as fast as the ticks are handled.
  void setInterval(double ms) { interval_ms_ = ms; }
  void start();         // tick 1 is due one interval from now
  void stop();
  void scheduleNext();  // after a tick was handled (or the frame it waited for came)

 signals:
  void tick();

 private:
  QTimer timer_;
  QElapsedTimer since_start_;         // tick n is due at n * interval
  double interval_ms_ = 1000.0 / 30;  // RealSense records at 30 fps; HO-Cap stores no timestamps
  long ticks_ = 0;
};

}  // namespace hocap::studio
