#include "problem_guard.h"

#include <QCoreApplication>
#include <QThread>
#include <new>
#include <opencv2/core.hpp>

#include "io/format_error.h"

namespace hocap::views {

ProblemReporter& ProblemReporter::instance() {
  // Made on first use, from whichever thread, but always belonging to the UI thread so that
  // `found` is delivered there. Never destroyed: a worker may report while the app winds down.
  static ProblemReporter* reporter = [] {
    auto* r = new ProblemReporter;
    if (auto* app = QCoreApplication::instance()) r->moveToThread(app->thread());
    return r;
  }();
  return *reporter;
}

void ProblemReporter::report(io::Problem problem) {
  // Queued even on the UI thread: the receiver changes models, which must not happen in the
  // middle of the paint or the load that failed.
  QMetaObject::invokeMethod(this, [this, p = std::move(problem)] { emit found(p); }, Qt::QueuedConnection);
}

io::Problem problemOf(const std::exception& error, const std::string& file, int frame) {
  io::Problem p;
  p.frame = frame;
  p.file = file;
  if (const auto* f = dynamic_cast<const io::FormatError*>(&error)) {
    p.file = f->file().string();
    p.message = f->detail();
  } else if (const auto* cv = dynamic_cast<const cv::Exception*>(&error)) {
    p.message = "cannot be shown (OpenCV: " + cv->err + ")";
  } else if (dynamic_cast<const std::bad_alloc*>(&error)) {
    p.message = "cannot be shown: it needs more memory than there is";
  } else {
    p.message = std::string("cannot be shown: ") + error.what();
  }
  return p;
}

bool guarded(const std::string& file, const std::function<void()>& body, int frame) {
  try {
    body();
    return true;
  } catch (const std::exception& e) {
    ProblemReporter::instance().report(problemOf(e, file, frame));
  } catch (...) {
    ProblemReporter::instance().report({file, "cannot be shown: an unknown error", frame});
  }
  return false;
}

}  // namespace hocap::views
