#pragma once
// `--screenshot FILE`: once the sequence is open and its first frame is in every feed and in
// the 3D view, the whole window is saved as PNG and the application quits (exit 1 on failure,
// with the reason on stderr), so docs, CI and bug reports get the window as a user sees it.
#include <QString>

class QPixmap;

namespace hocap::studio {

class MainWindow;

// `pixmap` encoded as `format` (null: the one the file's suffix names, else PNG) and written
// with io::writeFileAtomic: never half a screenshot, never through a link planted at the name.
// False when it cannot be encoded or written.
bool savePixmapAtomic(const QPixmap& pixmap, const QString& file, const char* format = nullptr);

void captureWhenReady(MainWindow& window, const QString& file, int timeoutMs = 120000);

}  // namespace hocap::studio
