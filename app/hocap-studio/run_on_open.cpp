#include "run_on_open.h"

#include <QDockWidget>
#include <QTimer>
#include <cstdio>

#include "main_window.h"
#include "detect/external_worker.h"
#include "pipeline/runner.h"
#include "pipeline/stage_params.h"
#include "pipeline_panel.h"

namespace hocap::studio {

QList<QCommandLineOption> runSettingOptions() {
  return {
      {QStringLiteral("worker"), QStringLiteral("KIND=COMMAND: a lab's model doing a stage's job in the panel's runs, as hocap run --worker; repeatable"), QStringLiteral("KIND=COMMAND")},
      {QStringLiteral("worker-timeout"), QStringLiteral("seconds a worker may take per request (default 60)"), QStringLiteral("S"), QStringLiteral("60")},
      {QStringLiteral("masks"), QStringLiteral("masks the stages after segment read: auto, sam2 or studio"), QStringLiteral("SOURCE"), QStringLiteral("auto")},
      {QStringLiteral("registry"), QStringLiteral("the object registry pose fusion uses (default: $HOCAP_REGISTRY, else the user's)"), QStringLiteral("FILE")},
      {QStringLiteral("param"), QStringLiteral("STAGE.KEY=VALUE: a stage parameter other than its default, as hocap run --param; repeatable"), QStringLiteral("STAGE.KEY=VALUE")},
      {QStringLiteral("threads"), QStringLiteral("worker threads of the panel's runs (default: one per core)"), QStringLiteral("N"), QStringLiteral("0")},
      {QStringLiteral("redetect"), QStringLiteral("re-run detectors even where imported results exist")},
      {QStringLiteral("overwrite"), QStringLiteral("let the labels stage replace existing annotations")},
      {QStringLiteral("hand-window"), QStringLiteral("hand-fit's window pass radius in frames (default 0, off)"), QStringLiteral("N"), QStringLiteral("0")},
      {QStringLiteral("mano-dir"), QStringLiteral("folder holding MANO_RIGHT.pkl and MANO_LEFT.pkl"), QStringLiteral("DIR")},
  };
}

bool applyRunSettings(const QCommandLineParser& cli, MainWindow& window) {
  pipeline::RunRequest r;
  bool ok = true;
  for (const auto& w : cli.values(QStringLiteral("worker"))) r.workers.push_back(w.toStdString());
  r.worker_timeout_s = cli.value(QStringLiteral("worker-timeout")).toDouble(&ok);
  if (!ok || !(r.worker_timeout_s > 0)) {
    std::fprintf(stderr, "hocap-studio: --worker-timeout %s: expected seconds above 0\n", qPrintable(cli.value(QStringLiteral("worker-timeout"))));
    return false;
  }
  r.masks = cli.value(QStringLiteral("masks")).toStdString();
  r.registry = cli.value(QStringLiteral("registry")).toStdString();
  r.threads = cli.value(QStringLiteral("threads")).toInt(&ok);
  r.hand_window = ok ? cli.value(QStringLiteral("hand-window")).toInt(&ok) : 0;
  if (!ok) {
    std::fprintf(stderr, "hocap-studio: --threads and --hand-window take whole numbers\n");
    return false;
  }
  r.redetect = cli.isSet(QStringLiteral("redetect"));
  r.overwrite = cli.isSet(QStringLiteral("overwrite"));
  r.mano_dir = cli.value(QStringLiteral("mano-dir")).toStdString();
  try {
    for (const auto& p : cli.values(QStringLiteral("param"))) {
      try {
        pipeline::parseParamAssignment(p.toStdString(), r.params);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(std::string("--param ") + e.what());
      }
    }
    // What makeContext checks without a recording: the rest is checked when a run starts.
    if (r.masks != "auto" && r.masks != "sam2" && r.masks != "studio") throw std::invalid_argument("--masks " + r.masks + ": expected auto, sam2 or studio");
    if (r.threads < 0 || r.hand_window < 0 || r.hand_window > 30) throw std::invalid_argument("--threads must not be negative, --hand-window is from 0 to 30");
    for (const auto& w : r.workers) detect::ExternalWorker check(pipeline::parseWorkerOption(w, r.worker_timeout_s));
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "hocap-studio: %s\n", e.what());
    return false;
  }
  window.pipelinePanel()->setRunSettings(r);
  return true;
}

bool runWhenOpen(MainWindow& window, const QString& stagesText, const QString& framesText) {
  std::vector<std::string> stages;
  try {
    stages = pipeline::parseStageList(stagesText.toStdString());  // checked now; run as the recording takes them
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "hocap-studio: --run: %s\n", e.what());
    return false;
  }
  const std::string frames = framesText.toStdString();
  QObject::connect(&window, &MainWindow::sequenceOpened, &window, [&window, stages, frames, stagesText] {
    pipeline::FrameRange range = pipeline::FrameRange::all(window.numFrames());
    if (!frames.empty()) {
      try {
        range = pipeline::parseFrameRange(frames, window.numFrames());
      } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "hocap-studio: --frames: %s\n", e.what());
        return;
      }
    }
    // `all` on this recording, as hocap run takes it (no HoloLens: its stage left out).
    std::string note;
    const auto mine = window.data() ? pipeline::stagesFor(window.data()->sequence(), stagesText.toStdString(), &note) : stages;
    if (!note.empty()) std::fprintf(stderr, "hocap-studio: %s\n", note.c_str());
    std::fprintf(stderr, "hocap-studio: running %zu stage(s) on %s\n", mine.size(), range.text().c_str());
    window.pipelinePanel()->runStages(mine, range.begin, range.end);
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
