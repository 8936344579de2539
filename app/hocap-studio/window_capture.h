#pragma once
// `--screenshot FILE`: once the sequence is open and its first frame is in every feed and in
// the 3D view, the whole window is saved as PNG and the application quits (exit 1 on failure,
// with the reason on stderr), so docs, CI and bug reports get the window as a user sees it.
#include <QString>

namespace hocap::studio {

class MainWindow;

void captureWhenReady(MainWindow& window, const QString& file, int timeoutMs = 120000);

}  // namespace hocap::studio
