#include "labelling_window.h"

#include <QApplication>
#include <QMessageBox>
#include <QTimer>
#include <cstdio>
#include <QStatusBar>

#include "eval/label_store.h"
#include "eval/labelling_session.h"
#include "eval/labelling_targets.h"
#include "labelling_view.h"
#include "objects/object_registry.h"
#include "window_capture.h"

namespace hocap::studio {

LabellingWindow::LabellingWindow(const std::filesystem::path& registry, const QString& set, const QString& annotator, QWidget* parent)
    : QMainWindow(parent) {
  registry_ = std::make_unique<objects::ObjectRegistry>(registry);
  store_ = std::make_unique<eval::LabelStore>(*registry_);
  session_ = std::make_unique<eval::LabellingSession>(*store_, set.toStdString(), annotator.trimmed().toStdString());
  // The keypoints come from the same registry file the labels go to.
  source_ = std::make_unique<eval::LabellingSource>(registry);
  view_ = new views::LabellingView(*session_, *source_, this);
  setCentralWidget(view_);
  setWindowTitle(QStringLiteral("Label set %1 — %2 — HO-Cap Studio").arg(set, annotator));
  statusBar()->showMessage(QStringLiteral("Click where the target is · drag to move · Space not visible · Enter finish, next · PgUp/PgDn previous/next "
                                          "image · C compare · A every target · wheel zoom, Z reset"));
  connect(view_, &views::LabellingView::failed, this, [this](const QString& message) {
    statusBar()->showMessage(message);
    QMessageBox::warning(this, QStringLiteral("Labelling"), message + QStringLiteral("\n\nThe screen shows what is stored."));
  });
  connect(view_, &views::LabellingView::allFinished, this, [this] {
    statusBar()->showMessage(QStringLiteral("Every image of the set is finished; Validation > Quality report measures the annotation against them"));
  });
  resize(1500, 900);
  view_->setFocus();
  view_->resume();
}

LabellingWindow::~LabellingWindow() {
  delete view_;  // first: it waits for its loads, which read the source
  view_ = nullptr;
}

int runLabelling(const QString& set, const QString& annotator, const QString& screenshot) {
  std::unique_ptr<LabellingWindow> window;
  try {
    window = std::make_unique<LabellingWindow>(objects::ObjectRegistry::defaultPath(), set, annotator);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hocap-studio: %s\n", e.what());
    return 2;
  }
  if (!screenshot.isEmpty()) {
    QObject::connect(window->view(), &views::LabellingView::imageShown, window.get(), [w = window.get(), screenshot] {
      // Once the thumbnails and the layout have settled.
      QTimer::singleShot(400, w, [w, screenshot] {
        const bool ok = savePixmapAtomic(w->grab(), screenshot);
        if (!ok) std::fprintf(stderr, "hocap-studio: cannot write %s\n", qPrintable(screenshot));
        QCoreApplication::exit(ok ? 0 : 1);
      });
    }, Qt::SingleShotConnection);
  }
  window->show();
  return QApplication::exec();
}

}  // namespace hocap::studio
