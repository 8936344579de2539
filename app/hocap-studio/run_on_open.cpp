#include "run_on_open.h"

#include <QDockWidget>
#include <QTimer>
#include <cstdio>

#include "main_window.h"
#include "pipeline/runner.h"
#include "pipeline_panel.h"

namespace hocap::studio {

bool runWhenOpen(MainWindow& window, const QString& stagesText, const QString& framesText) {
  std::vector<std::string> stages;
  try {
    stages = pipeline::parseStageList(stagesText.toStdString());
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "hocap-studio: --run: %s\n", e.what());
    return false;
  }
  const std::string frames = framesText.toStdString();
  QObject::connect(&window, &MainWindow::sequenceOpened, &window, [&window, stages, frames] {
    pipeline::FrameRange range = pipeline::FrameRange::all(window.numFrames());
    if (!frames.empty()) {
      try {
        range = pipeline::parseFrameRange(frames, window.numFrames());
      } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "hocap-studio: --frames: %s\n", e.what());
        return;
      }
    }
    std::fprintf(stderr, "hocap-studio: running %zu stage(s) on %s\n", stages.size(), range.text().c_str());
    window.pipelinePanel()->runStages(stages, range.begin, range.end);
    // The progress on stderr too, so a script (or a test) sees how far the run got.
    auto* ticker = new QTimer(&window);
    QObject::connect(ticker, &QTimer::timeout, &window, [&window, ticker] {
      const auto* job = window.pipelinePanel()->job();
      if (!job) return;
      const auto snap = job->snapshot();
      for (const auto& s : snap.stages)
        if (s.state == pipeline::StageState::Running) std::fprintf(stderr, "hocap-studio: %s %d/%d\n", s.stage.c_str(), s.done, s.total);
      if (snap.finished) {
        std::fprintf(stderr, "hocap-studio: run %s\n", snap.ok ? "finished" : snap.cancelled ? "cancelled" : "failed");
        ticker->stop();
      }
    });
    ticker->start(500);
  }, Qt::SingleShotConnection);
  return true;
}

}  // namespace hocap::studio
