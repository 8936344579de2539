#include "window_capture.h"

#include <QApplication>
#include <QBuffer>
#include <QFileInfo>
#include <QImage>
#include <QPixmap>
#include <QTimer>
#include <cstdio>
#include <memory>
#include <string>

#include "io/atomic_write.h"
#include "main_window.h"

namespace hocap::studio {

bool savePixmapAtomic(const QPixmap& pixmap, const QString& file, const char* format) {
  if (pixmap.isNull()) return false;
  const QByteArray suffix = QFileInfo(file).suffix().toLatin1().toUpper();
  if (!format) format = suffix.isEmpty() ? "PNG" : suffix.constData();
  QByteArray bytes;
  QBuffer buffer(&bytes);
  if (!buffer.open(QIODevice::WriteOnly) || !pixmap.save(&buffer, format)) return false;
  try {
    io::writeFileAtomic(file.toStdString(), std::string_view(bytes.constData(), static_cast<std::size_t>(bytes.size())));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hocap-studio: %s\n", e.what());
    return false;
  }
  return true;
}

namespace {

// The Problems dock's rows on stderr, one a line: what the window lists for a script or a test
// that takes the screenshot without looking at the window.
void printProblems(const MainWindow& window) {
  for (const auto& p : window.problems()) {
    const std::string frame = p.frame >= 0 ? " (frame " + std::to_string(p.frame) + ")" : "";
    std::fprintf(stderr, "hocap-studio: problem: %s%s: %s\n", p.file.c_str(), frame.c_str(), p.message.c_str());
  }
}

}  // namespace

void captureWhenReady(MainWindow& window, const QString& file, int timeoutMs) {
  struct State {
    bool grid = false, scene = false, done = false;
  };
  auto st = std::make_shared<State>();
  // Exit 2 when the input cannot be opened (the CLI contract), 1 when it opened but did not show.
  auto fail = [st](const QString& why, int code) {
    if (st->done) return;
    st->done = true;
    std::fprintf(stderr, "hocap-studio: no screenshot: %s\n", qPrintable(why));
    QApplication::exit(code);
  };
  auto maybeGrab = [st, &window, file] {
    if (st->done || !st->grid || !st->scene) return;
    st->done = true;
    // A moment for the last paints to land, then the window as it is on screen.
    QTimer::singleShot(400, &window, [&window, file] {
      const QPixmap shot = window.grab();
      if (!savePixmapAtomic(shot, file, "PNG")) {
        std::fprintf(stderr, "hocap-studio: cannot write the screenshot %s\n", qPrintable(file));
        QApplication::exit(1);
        return;
      }
      std::fprintf(stderr, "hocap-studio: screenshot %s (%dx%d)\n", qPrintable(file), shot.width(), shot.height());
      printProblems(window);
      QApplication::exit(0);
    });
  };
  QObject::connect(&window, &MainWindow::openFailed, &window, [fail](const QString& why) { fail(why, 2); });
  QObject::connect(&window, &MainWindow::frameShown, &window, [st, maybeGrab](int) {
    st->grid = true;
    maybeGrab();
  });
  QObject::connect(&window, &MainWindow::sceneShown, &window, [st, maybeGrab](int) {
    st->scene = true;
    maybeGrab();
  });
  QTimer::singleShot(timeoutMs, &window, [fail] { fail(QStringLiteral("the sequence did not show within the time-out"), 1); });
}

}  // namespace hocap::studio
