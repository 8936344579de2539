#pragma once
// What lets a second bag import continue the first one's files: the identity both must share,
// the state file with its checkpoint, the lock that keeps two imports of one recording apart,
// and the clean-up of a crashed run's temporary files.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "capture/bag_import.h"
#include "capture/topic_map.h"
#include "io/file_lock.h"

namespace hocap::capture {

// What must match for a second run to continue the first one's files.
nlohmann::json identityOf(const BagImportOptions& o, const std::filesystem::path& bag, const TopicMap& map);
void writeState(const std::filesystem::path& file, const nlohmann::json& identity, int numFrames, int checkpoint, bool finished);
// A run that died before its first state file leaves only processed/import/ behind.
bool onlyImportRecords(const std::filesystem::path& seq);
// A crashed run leaves temporary files beside the frames (atomic_write's ".<name>.tmp.*").
void removeStaleTemporaries(const std::filesystem::path& seq);

// Two imports into one recording would delete each other's temporary files: one at a time. On
// a file system without locks the import goes on and says so (note).
class ImportLock {
 public:
  explicit ImportLock(const std::filesystem::path& file)
      : lock_(file, io::FileLock::Wait::NotAtAll, "another import is writing this recording now", true),
        note(lock_.note().empty() ? std::string() : lock_.note() + ": do not run two imports of this recording at once") {}

 private:
  io::FileLock lock_;

 public:
  const std::string note;  // set when the file system cannot lock
};

}  // namespace hocap::capture
