#include "io/file_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "io/format_error.h"

namespace hocap::io {

FileLock::FileLock(const std::filesystem::path& file, Wait wait, const std::string& busy, bool mayGoUnlocked) {
  std::error_code ec;
  std::filesystem::create_directories(file.parent_path(), ec);
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw FormatError(file, std::string("cannot create the lock file: ") + std::strerror(errno));
  int rc;
  do {
    rc = ::flock(fd_, LOCK_EX | (wait == Wait::NotAtAll ? LOCK_NB : 0));
  } while (rc != 0 && errno == EINTR);
  if (rc == 0) return;
  const int why = errno;
  if (why == EWOULDBLOCK) {
    ::close(fd_);
    throw FormatError(file, busy);
  }
  if (!mayGoUnlocked) {
    ::close(fd_);
    throw FormatError(file, std::string("cannot be locked: ") + std::strerror(why));
  }
  note_ = "no lock on " + file.string() + " (" + std::strerror(why) + ")";
}

FileLock::~FileLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace hocap::io
