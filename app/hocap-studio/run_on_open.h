#pragma once
// `hocap-studio SEQ --run STAGES [--frames A:B]`: the window opens the sequence and starts the
// run in its pipeline panel, as if the user had pressed Run, printing the stages' progress on
// stderr; a script can open a recording, start its annotation and leave it to the annotator.
#include <QCommandLineOption>
#include <QCommandLineParser>
#include <QString>
#include <vector>

namespace hocap::studio {

class MainWindow;

// The run settings `hocap run` takes (--worker, --masks, --registry, --param, ...), declared on
// the window's command line too: the pipeline panel's runs are then asked what a `hocap run`
// with the same options is asked.
QList<QCommandLineOption> runSettingOptions();
// False (with a message on stderr) for a setting `hocap run` would refuse (a worker that is not
// there, an unknown parameter, a value out of range).
bool applyRunSettings(const QCommandLineParser& cli, MainWindow& window);

// False (with a message on stderr) when STAGES names an unknown stage.
bool runWhenOpen(MainWindow& window, const QString& stages, const QString& frames);

}  // namespace hocap::studio
