#pragma once
// `hocap-studio SEQ --run STAGES [--frames A:B]`: the window opens the sequence and starts the
// run in its pipeline panel, as if the user had pressed Run, printing the stages' progress on
// stderr; a script can open a recording, start its annotation and leave it to the annotator.
#include <QString>

namespace hocap::studio {

class MainWindow;

// False (with a message on stderr) when STAGES names an unknown stage.
bool runWhenOpen(MainWindow& window, const QString& stages, const QString& frames);

}  // namespace hocap::studio
