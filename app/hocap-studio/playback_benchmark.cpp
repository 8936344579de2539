#include "playback_benchmark.h"

#include <QApplication>
#include <QElapsedTimer>
#include <QTimer>
#include <algorithm>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <vector>

#include "camera_grid.h"
#include "frame_prefetcher.h"
#include "main_window.h"
#include "review/view_frame.h"
#include "scene_feeder.h"
#include "scene_view.h"

namespace hocap::studio {

namespace {

// Without the prefetcher: every feed decoded on the thread that also draws, then painted into
// the same grid. At the grid's own sizes this is what the background threads and the cache buy;
// at full size it is how a script shows a recording (decode everything, shrink for the screen).
double baselineFramesPerSecond(MainWindow& w, int frames, bool fullSize) {
  const auto data = w.data();
  const review::Layers layers = review::kMasks | review::kKeypoints;
  QElapsedTimer t;
  t.start();
  for (int i = 0; i < frames; ++i) {
    views::GridFrame g;
    g.frame = i % data->numFrames();
    for (int v = 0; v < data->numViews(); ++v) {
      const auto f = review::readViewFrame(*data, v, g.frame, fullSize ? 1 : w.prefetcher()->reduce(v), layers);
      g.images.push_back(views::toDisplayImage(review::composeViewFrame(f, layers)));
      g.errors.push_back(QString::fromStdString(f.error));
    }
    w.grid()->showFrame(g);
    w.grid()->repaint();
  }
  return frames * 1000.0 / static_cast<double>(std::max<qint64>(1, t.elapsed()));
}

class Benchmark : public QObject {
 public:
  Benchmark(MainWindow& w, PlaybackBenchmarkOptions o) : QObject(&w), w_(w), o_(o) {}

  void start() {
    const int n = w_.numFrames();
    // Fewer cached frames than the sequence has: every displayed frame is decoded anew.
    w_.prefetcher()->setCapacity(std::min(24, std::max(4, n / 2)));
    w_.setLayers(review::kMasks | review::kKeypoints);
    w_.setLoop(true);
    connect(&w_, &MainWindow::frameShown, this, [this](int) { onGridFrame(); });
    connect(&w_, &MainWindow::sceneShown, this, [this](int f) { onSceneFrame(f); });
    phase_ = Phase::Paced;
    beginPlayback(1000.0 / 30);
  }

 private:
  enum class Phase { Paced, Unpaced, Scene, Jumps, Done };

  void beginPlayback(double intervalMs) {
    shown_ = 0;
    scenes_ = 0;
    stallsAtStart_ = w_.stalledTicks();
    w_.setPlaybackInterval(intervalMs);
    w_.requestFrame(0);
    w_.setPlaying(true);
  }

  void onGridFrame() {
    if (phase_ == Phase::Jumps) return onJumpShown();
    if (phase_ != Phase::Paced && phase_ != Phase::Unpaced) return;
    ++shown_;
    if (const auto g = w_.prefetcher()->frame(w_.currentFrame())) decodeMs_ += g->decodeMs, ++decoded_;
    if (shown_ == o_.warmup) {
      clock_.start();
      scenes_ = 0;
      stallsAtStart_ = w_.stalledTicks();
    }
    if (shown_ < o_.warmup + o_.frames) return;
    const double seconds = static_cast<double>(clock_.nsecsElapsed()) / 1e9;
    const double fps = o_.frames / seconds;
    w_.setPlaying(false);
    std::fprintf(stderr, "playback benchmark: grid %s: %.1f frames/s\n", phase_ == Phase::Paced ? "paced" : "unpaced", fps);
    if (phase_ == Phase::Paced) {
      pacedFps_ = fps;
      pacedSceneFps_ = scenes_ / seconds;
      pacedStalls_ = w_.stalledTicks() - stallsAtStart_;
      phase_ = Phase::Unpaced;
      QTimer::singleShot(200, this, [this] { beginPlayback(0); });
    } else {
      unpacedFps_ = fps;
      unpacedSceneFps_ = scenes_ / seconds;
      phase_ = Phase::Scene;
      QTimer::singleShot(200, this, [this] { beginScene(); });
    }
  }

  // The 3D view alone: each frame built (on the feeder's thread) and rendered before the next.
  void beginScene() {
    w_.setPlaybackInterval(1000.0 / 30);
    sceneCount_ = 0;
    nextScene_ = 0;
    w_.feeder()->request(nextScene_, review::CloudDetail::Coarse);
  }

  void onSceneFrame(int frame) {
    ++scenes_;
    if (phase_ != Phase::Scene || frame != nextScene_) return;
    ++sceneCount_;
    if (sceneCount_ == 10) sceneClock_.start();
    if (sceneCount_ >= 10 + o_.frames / 2) {
      sceneFps_ = (sceneCount_ - 10) / (static_cast<double>(sceneClock_.nsecsElapsed()) / 1e9);
      renderMs_ = w_.scene()->lastRenderMs();
      buildMs_ = w_.feeder()->lastBuildMs();
      phase_ = Phase::Jumps;
      QTimer::singleShot(200, this, [this] { nextJump(); });
      return;
    }
    nextScene_ = (nextScene_ + 1) % w_.numFrames();
    w_.feeder()->request(nextScene_, review::CloudDetail::Coarse);
  }

  // A random frame, never decoded before the jump: the cache is emptied first.
  void nextJump() {
    if (static_cast<int>(jumpMs_.size()) >= o_.jumps) return finish();
    std::uniform_int_distribution<int> pick(0, w_.numFrames() - 1);
    int f = pick(rng_);
    if (f == w_.currentFrame()) f = (f + w_.numFrames() / 2) % w_.numFrames();
    jumpTarget_ = f;
    w_.prefetcher()->clear();
    jumpClock_.start();
    w_.requestFrame(f);
  }

  void onJumpShown() {
    if (w_.currentFrame() != jumpTarget_) return;
    w_.grid()->repaint();  // painted, not only handed over
    jumpMs_.push_back(static_cast<double>(jumpClock_.nsecsElapsed()) / 1e6);
    jumpTarget_ = -1;
    QTimer::singleShot(60, this, [this] { nextJump(); });
  }

  void finish() {
    phase_ = Phase::Done;
    std::sort(jumpMs_.begin(), jumpMs_.end());
    const double median = jumpMs_.empty() ? 0 : jumpMs_[jumpMs_.size() / 2];
    const double worst = jumpMs_.empty() ? 0 : jumpMs_.back();
    const auto data = w_.prefetcher() ? w_.grid()->tileCount() : 0;
    const int baselineFrames = 30;
    std::fprintf(stderr, "playback benchmark: baselines (%d frames decoded and painted on the UI thread)...\n", baselineFrames);
    const double sameSize = baselineFramesPerSecond(w_, baselineFrames, false);
    const double fullSize = baselineFramesPerSecond(w_, baselineFrames, true);
    // With --json, stdout is the one JSON document; the words go to stderr.
    FILE* text = o_.json ? stderr : stdout;
    std::fprintf(text, "playback benchmark: %d feeds, %d frames looped over %d displayed frames (after %d warm-up); cache %d frames, so every frame is decoded again\n",
                 data, w_.numFrames(), o_.frames, o_.warmup, w_.prefetcher()->capacity());
    std::fprintf(text, "  grid with masks + keypoints, paced at 30 fps: %.1f displayed frames/s (%d ticks waited for a frame); 3D view meanwhile %.1f frames/s\n",
                 pacedFps_, pacedStalls_, pacedSceneFps_);
    std::fprintf(text, "  grid with masks + keypoints, unpaced:         %.1f displayed frames/s; 3D view meanwhile %.1f frames/s\n", unpacedFps_, unpacedSceneFps_);
    std::fprintf(text, "  3D view alone (coarse cloud, build and render in turn): %.1f frames/s (last build %.0f ms on its thread, render %.0f ms)\n", sceneFps_,
                 buildMs_, renderMs_);
    std::fprintf(text, "  decoding: %.1f ms of CPU per frame for all feeds (on 2 threads)\n", decoded_ ? decodeMs_ / decoded_ : 0.0);
    std::fprintf(text, "  random jump to a frame not decoded yet, until painted: median %.0f ms, worst %.0f ms over %zu jumps\n", median, worst, jumpMs_.size());
    std::fprintf(text, "  baseline without the prefetcher, same sizes decoded and painted on the UI thread: %.1f frames/s (unpaced grid: %.1fx)\n", sameSize,
                 sameSize > 0 ? unpacedFps_ / sameSize : 0.0);
    std::fprintf(text, "  baseline as a script shows frames, full size decoded on the UI thread: %.1f frames/s (unpaced grid: %.1fx)\n", fullSize,
                 fullSize > 0 ? unpacedFps_ / fullSize : 0.0);
    if (o_.json) {
      const nlohmann::json base{{"name", "same sizes decoded and painted on the UI thread, no prefetch"}, {"value", sameSize}};
      nlohmann::json j{{"benchmarks",
                        {{{"name", "playback-grid-paced"}, {"unit", "frames/s"}, {"ours", pacedFps_}, {"baseline", nullptr}, {"ratio", nullptr}, {"notes", "9 feeds, masks + keypoints, 30 fps pace (the most it can show)"}},
                         {{"name", "playback-grid-unpaced"}, {"unit", "frames/s"}, {"ours", unpacedFps_}, {"baseline", base}, {"ratio", sameSize > 0 ? unpacedFps_ / sameSize : 0}, {"notes", "full-size baseline " + std::to_string(fullSize)}},
                         {{"name", "playback-3d"}, {"unit", "frames/s"}, {"ours", sceneFps_}, {"baseline", nullptr}, {"ratio", nullptr}, {"notes", "coarse cloud"}},
                         {{"name", "random-jump"}, {"unit", "ms"}, {"ours", median}, {"baseline", nullptr}, {"ratio", nullptr}, {"notes", "worst " + std::to_string(worst)}}}}};
      std::printf("%s\n", j.dump(2).c_str());
    }
    std::fflush(stdout);
    QApplication::exit(0);
  }

  MainWindow& w_;
  PlaybackBenchmarkOptions o_;
  Phase phase_ = Phase::Paced;
  int shown_ = 0, scenes_ = 0, stallsAtStart_ = 0, pacedStalls_ = 0;
  QElapsedTimer clock_, sceneClock_, jumpClock_;
  double pacedFps_ = 0, pacedSceneFps_ = 0, unpacedFps_ = 0, unpacedSceneFps_ = 0, sceneFps_ = 0, renderMs_ = 0, buildMs_ = 0;
  int sceneCount_ = 0, nextScene_ = 0, jumpTarget_ = -1;
  std::vector<double> jumpMs_;
  double decodeMs_ = 0;
  int decoded_ = 0;
  std::mt19937 rng_{7};
};

}  // namespace

void runPlaybackBenchmarkWhenOpen(MainWindow& window, PlaybackBenchmarkOptions options) {
  QObject::connect(&window, &MainWindow::openFailed, &window, [](const QString& why) {
    std::fprintf(stderr, "hocap-studio: benchmark not run: %s\n", qPrintable(why));
    QApplication::exit(2);
  });
  // A benchmark that cannot finish says so instead of hanging a CI job.
  QTimer::singleShot(600000, &window, [] {
    std::fprintf(stderr, "hocap-studio: the playback benchmark did not finish within 10 minutes\n");
    QApplication::exit(1);
  });
  QObject::connect(
      &window, &MainWindow::sequenceOpened, &window,
      [&window, options] {
        if (window.numFrames() < 2) {
          std::fprintf(stderr, "hocap-studio: the playback benchmark needs a sequence of 2 frames or more\n");
          QApplication::exit(2);
          return;
        }
        // Let the first frame land before the clock starts.
        QTimer::singleShot(500, &window, [&window, options] { (new Benchmark(window, options))->start(); });
      },
      Qt::SingleShotConnection);
}

}  // namespace hocap::studio
