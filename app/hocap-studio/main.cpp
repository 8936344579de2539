// hocap-studio: the review window. hocap-studio [SEQ] [--demo] [--screenshot FILE]
// [--benchmark-playback [--benchmark-frames N] [--json]] [--run STAGES [--frames A:B]]
// [--label SET [--annotator NAME]] [--worker KIND=COMMAND]... [--masks S] [--registry F] [--param STAGE.KEY=VALUE]...
#include <QApplication>
#include <QCommandLineParser>
#include <QDir>
#include <QFileInfo>
#include <QTimer>
#include <cstdio>

#include "annotation_controller.h"
#include "labelling_window.h"
#include "main_window.h"
#include "run_on_open.h"
#include "playback_benchmark.h"
#include "scene_view.h"
#include "version.h"
#include "window_capture.h"

int main(int argc, char** argv) {
  // VTK needs a 3.2 core context from the start (stack-notes.md).
  hocap::views::SceneView::setDefaultSurfaceFormat();
  QApplication app(argc, argv);
  QApplication::setOrganizationName(QStringLiteral("HO-Cap Studio"));
  QApplication::setApplicationName(QStringLiteral("hocap-studio"));
  QApplication::setApplicationVersion(QString::fromLatin1(hocap::kVersion));

  QCommandLineParser cli;
  cli.setApplicationDescription(QStringLiteral("HO-Cap Studio: review multi-view hand-object annotations"));
  cli.addHelpOption();
  cli.addVersionOption();
  cli.addPositionalArgument(QStringLiteral("SEQ"), QStringLiteral("a sequence folder (<root>/subject_N/<date>)"), QStringLiteral("[SEQ]"));
  const QCommandLineOption demo(QStringLiteral("demo"), QStringLiteral("open the built-in demo sequence (made and cached on first use)"));
  const QCommandLineOption shot(QStringLiteral("screenshot"), QStringLiteral("save the window as PNG once the sequence shows, print the problems it lists on stderr, then quit"), QStringLiteral("FILE"));
  const QCommandLineOption bench(QStringLiteral("benchmark-playback"), QStringLiteral("measure playback and jump times, print them, quit"));
  const QCommandLineOption benchFrames(QStringLiteral("benchmark-frames"), QStringLiteral("displayed frames per measurement (default 300)"), QStringLiteral("N"), QStringLiteral("300"));
  const QCommandLineOption json(QStringLiteral("json"), QStringLiteral("with --benchmark-playback: also print the figures as JSON"));
  const QCommandLineOption run(QStringLiteral("run"), QStringLiteral("start these stages (all, or a comma-separated list) in the pipeline panel once SEQ shows"),
                               QStringLiteral("STAGES"));
  const QCommandLineOption frames(QStringLiteral("frames"), QStringLiteral("with --run: the half-open frame range A:B"), QStringLiteral("A:B"));
  const QCommandLineOption autosave(QStringLiteral("autosave-seconds"), QStringLiteral("seconds between autosaves of the review state (default 30)"),
                                    QStringLiteral("S"), QStringLiteral("30"));
  const QCommandLineOption label(QStringLiteral("label"), QStringLiteral("label the validation images of this label set (hocap labels sample)"),
                                 QStringLiteral("SET"));
  const QCommandLineOption annotator(QStringLiteral("annotator"), QStringLiteral("with --label: whose labels these are (default $USER)"),
                                     QStringLiteral("NAME"), qEnvironmentVariable("USER", QStringLiteral("annotator")));
  cli.addOptions({demo, shot, bench, benchFrames, json, run, frames, autosave, label, annotator});
  cli.addOptions(hocap::studio::runSettingOptions());
  cli.process(app);

  if (cli.isSet(label)) return hocap::studio::runLabelling(cli.value(label), cli.value(annotator), cli.value(shot));

  const QStringList args = cli.positionalArguments();
  if (args.size() > 1 || (args.size() == 1 && cli.isSet(demo))) {
    std::fprintf(stderr, "hocap-studio: give one sequence folder or --demo\n");
    return 2;
  }
  if (args.size() == 1 && !QFileInfo(args.front()).isDir()) {
    std::fprintf(stderr, "hocap-studio: %s: no such folder\n", qPrintable(args.front()));
    return 2;
  }
  if ((cli.isSet(shot) || cli.isSet(bench)) && args.isEmpty() && !cli.isSet(demo)) {
    std::fprintf(stderr, "hocap-studio: --screenshot and --benchmark-playback need SEQ or --demo\n");
    return 2;
  }

  // Screenshots and benchmarks use the default layout, not the user's last one.
  hocap::studio::MainWindow window(nullptr, !cli.isSet(shot) && !cli.isSet(bench));
  if (cli.isSet(shot)) hocap::studio::captureWhenReady(window, cli.value(shot));
  if (cli.isSet(bench)) {
    hocap::studio::PlaybackBenchmarkOptions o;
    o.frames = std::max(30, cli.value(benchFrames).toInt());
    o.json = cli.isSet(json);
    hocap::studio::runPlaybackBenchmarkWhenOpen(window, o);
  }
  if (!hocap::studio::applyRunSettings(cli, window)) return 2;
  window.annotation()->setAutosaveInterval(static_cast<int>(std::max(0.1, cli.value(autosave).toDouble()) * 1000));
  if (cli.isSet(run)) {
    if (args.isEmpty()) {
      std::fprintf(stderr, "hocap-studio: --run needs SEQ\n");
      return 2;
    }
    if (!hocap::studio::runWhenOpen(window, cli.value(run), cli.value(frames))) return 2;
  }
  window.show();
  if (cli.isSet(demo)) QTimer::singleShot(0, &window, [&window] { window.openDemo(); });
  else if (!args.isEmpty()) QTimer::singleShot(0, &window, [&window, seq = QDir(args.front()).absolutePath()] { window.openSequence(seq); });
  return app.exec();
}
