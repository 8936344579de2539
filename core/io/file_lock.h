#pragma once
// An advisory lock (flock) on a file beside what it guards, held for the object's lifetime: one
// writer of a cluster job's plan at a time, one import into a recording at a time.
#include <filesystem>
#include <string>

namespace hocap::io {

class FileLock {
 public:
  enum class Wait { UntilFree, NotAtAll };
  // Creates the file (and its folder). With Wait::NotAtAll a lock another process holds throws
  // FormatError naming the file with `busy`. A file system without locks (Lustre without
  // -o flock, some NFS) throws too, unless `mayGoUnlocked`: then note() says why there is no lock
  // and the caller goes on.
  FileLock(const std::filesystem::path& file, Wait wait, const std::string& busy, bool mayGoUnlocked = false);
  ~FileLock();
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

  const std::string& note() const { return note_; }

 private:
  int fd_ = -1;
  std::string note_;
};

}  // namespace hocap::io
