#pragma once
// The GUI's one catch. Whatever a bad file throws while its data is loaded or painted (an
// io::FormatError, a cv::Exception from a decoder or a drawing call, nlohmann's errors,
// std::bad_alloc from a size read off the file) becomes an io::Problem that the window lists
// in its Problems dock; the exception never reaches Qt's event loop (which would abort the
// window) and the rest of the recording stays usable.
//
// Use guarded() around every load and every paint of data on the UI thread, and around the
// body of every QtConcurrent task whose result a slot reads (QFuture::result() rethrows what
// the task threw).
#include <QObject>
#include <functional>
#include <optional>
#include <string>

#include "io/problem.h"

namespace hocap::views {

// Where the problems found by guarded() go: one per application, living on the UI thread.
// report() may be called from any thread: `found` is always emitted on the UI thread, later
// (never inside the paint or the load that failed).
class ProblemReporter : public QObject {
  Q_OBJECT
 public:
  static ProblemReporter& instance();
  void report(io::Problem problem);

 signals:
  void found(const hocap::io::Problem& problem);

 private:
  ProblemReporter() = default;
};

// The problem an exception describes: a FormatError names its own file (and says what is
// wrong without it); any other exception is laid on `file`, the data that was being read.
io::Problem problemOf(const std::exception& error, const std::string& file, int frame = -1);

// Runs `body`. True when it ran through; false when it threw, the problem then reported to
// ProblemReporter under `file` (see problemOf) and `frame` (-1: the whole file).
bool guarded(const std::string& file, const std::function<void()>& body, int frame = -1);

// The same for a body with a value: nullopt when it threw.
template <typename T>
std::optional<T> guardedValue(const std::string& file, const std::function<T()>& body, int frame = -1) {
  std::optional<T> out;
  guarded(file, [&] { out = body(); }, frame);
  return out;
}

}  // namespace hocap::views
