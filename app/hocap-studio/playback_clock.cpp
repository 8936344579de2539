#include "playback_clock.h"

#include <algorithm>

namespace hocap::studio {

PlaybackClock::PlaybackClock(QObject* parent) : QObject(parent) {
  timer_.setTimerType(Qt::PreciseTimer);
  timer_.setSingleShot(true);
  connect(&timer_, &QTimer::timeout, this, &PlaybackClock::tick);
}

void PlaybackClock::start() {
  since_start_.restart();
  ticks_ = 0;
  scheduleNext();
}

void PlaybackClock::stop() { timer_.stop(); }

void PlaybackClock::scheduleNext() {
  constexpr double kStallMs = 200;  // later than this: start over instead of catching up
  ++ticks_;
  const double due = static_cast<double>(ticks_) * interval_ms_;
  double wait = due - static_cast<double>(since_start_.nsecsElapsed()) / 1e6;
  if (wait < -kStallMs) {
    since_start_.restart();
    ticks_ = 0;
    wait = interval_ms_;
  }
  timer_.start(static_cast<int>(std::max(0.0, wait)));
}

}  // namespace hocap::studio
