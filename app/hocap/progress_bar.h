#pragma once
// A progress bar on stderr when it is a terminal, a line every 10% otherwise (logs, CI).
#include <unistd.h>

#include <cstdio>
#include <mutex>
#include <string>

namespace hocap::cli {

class ProgressBar {
 public:
  ProgressBar(std::string command, std::string unit) : command_(std::move(command)), unit_(std::move(unit)) {}

  void update(int done, int total, const std::string& what = "") {
    std::lock_guard lock(mutex_);
    if (total <= 0) return;
    if (what != what_) {  // a new phase starts its own bar
      if (tty_ && last_ >= 0) std::fprintf(stderr, "\n");
      what_ = what;
      last_ = -1;
    }
    const std::string label = what.empty() ? unit_ : what;
    if (tty_) {
      const int width = 40, filled = width * done / total;
      std::fprintf(stderr, "\r%s [%s%s] %d/%d %s", command_.c_str(), std::string(static_cast<std::size_t>(filled), '#').c_str(),
                   std::string(static_cast<std::size_t>(width - filled), '.').c_str(), done, total, label.c_str());
      last_ = 0;
      if (done == total) std::fprintf(stderr, "\n"), last_ = -1;
    } else if (done * 10 / total != last_ || done == total) {
      last_ = done * 10 / total;
      std::fprintf(stderr, "%s: %s %d/%d\n", command_.c_str(), label.c_str(), done, total);
    }
  }

 private:
  std::mutex mutex_;
  std::string command_, unit_, what_;
  bool tty_ = isatty(STDERR_FILENO) != 0;
  int last_ = -1;
};

}  // namespace hocap::cli
