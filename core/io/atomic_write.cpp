#include "io/atomic_write.h"

#include <fcntl.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>

#include "io/format_error.h"

namespace hocap::io {
namespace fs = std::filesystem;
namespace {

constexpr int kNameAttempts = 32;

std::string errnoText() { return std::strerror(errno); }

// 64 bits nobody can guess, so nobody can plant a file or a link at the temporary's name ahead
// of us (the name is not the pid and a counter any more).
std::uint64_t randomBits() {
  std::uint64_t bits = 0;
  if (::getrandom(&bits, sizeof bits, GRND_NONBLOCK) == static_cast<ssize_t>(sizeof bits)) return bits;
  thread_local std::random_device device;
  return (static_cast<std::uint64_t>(device()) << 32) ^ device();
}

// ".<name>.tmp.<16 hex digits><ext>": hidden, recognised by bag_import's cleanup (".tmp."), and
// with the target's extension for libraries that choose a format by it.
fs::path temporaryPathFor(const fs::path& path, bool keepExtension) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string name = path.filename().string();
  const std::string ext = keepExtension ? path.extension().string() : std::string();
  // Within NAME_MAX (255) even for a long target name.
  if (name.size() > 180) name.resize(180);
  std::string suffix(16, '0');
  std::uint64_t bits = randomBits();
  for (auto& c : suffix) {
    c = kHex[bits & 0xf];
    bits >>= 4;
  }
  return path.parent_path() / ("." + name + ".tmp." + suffix + (ext.size() <= 16 ? ext : std::string()));
}

// The permission bits the new file gets: the old file's, if there is one. The set-id bits are
// not carried over to a file whose content this process wrote.
struct TargetMode {
  bool exists = false;
  mode_t mode = 0;
};
TargetMode targetMode(const fs::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode)) return {true, st.st_mode & 0777};
  return {};
}

void makeParent(const fs::path& path) {
  if (!path.has_parent_path()) return;
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  if (ec) throw FormatError(path, "cannot create folder: " + ec.message());
}

// Flushes (when asked) and closes `fd`; the reason of the first failure, empty if none. The
// descriptor is closed in every case.
std::string flushAndClose(int fd, bool flush) {
  std::string why;
  if (flush && ::fsync(fd) != 0) why = errnoText();
  if (::close(fd) != 0 && why.empty()) why = errnoText();
  return why;
}

struct Temporary {
  fs::path path;
  int fd = -1;
};

// Creates the temporary exclusively (never an existing file, never through a link), with the
// target's mode; a name taken by chance is retried with new random bits.
Temporary createTemporary(const fs::path& path, const TargetMode& mode, bool keepExtension) {
  for (int attempt = 0; attempt < kNameAttempts; ++attempt) {
    Temporary t{temporaryPathFor(path, keepExtension), -1};
    // 0600 while it is empty when the target has a mode of its own: never wider than the target.
    t.fd = ::open(t.path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, mode.exists ? 0600 : 0644);
    if (t.fd < 0 && errno == EEXIST) continue;
    if (t.fd < 0) throw FormatError(path, "cannot create temporary file: " + errnoText());
    if (mode.exists && ::fchmod(t.fd, mode.mode) != 0) {
      const std::string why = errnoText();
      ::close(t.fd);
      ::unlink(t.path.c_str());
      throw FormatError(path, "cannot set the temporary file's mode: " + why);
    }
    return t;
  }
  throw FormatError(path, "cannot create temporary file: " + std::to_string(kNameAttempts) + " random names were all taken");
}

// Renames the temporary over the target, then flushes the folder so the rename itself survives
// a crash (without it the new name may be lost while the file's data is on disk).
void publish(const fs::path& tmp, const fs::path& path, FileSync sync) {
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = errnoText();
    ::unlink(tmp.c_str());
    throw FormatError(path, "rename failed: " + why);
  }
  if (sync != FileSync::Now) return;
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  const int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir < 0) throw FormatError(path, "cannot open its folder to flush the rename: " + errnoText());
  // EINVAL: a file system that cannot flush a folder (some FUSE ones); nothing more to do there.
  const bool failed = ::fsync(dir) != 0 && errno != EINVAL;
  const std::string why = failed ? errnoText() : std::string();
  ::close(dir);
  if (failed) throw FormatError(path, "flush of its folder failed: " + why);
}

}  // namespace

void writeFileAtomic(const fs::path& path, std::span<const std::byte> bytes, FileSync sync) {
  makeParent(path);
  const Temporary tmp = createTemporary(path, targetMode(path), false);
  const auto* p = reinterpret_cast<const char*>(bytes.data());
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t n = ::write(tmp.fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = errnoText();
      ::close(tmp.fd);
      ::unlink(tmp.path.c_str());
      throw FormatError(path, "write failed: " + why);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (const std::string why = flushAndClose(tmp.fd, sync == FileSync::Now); !why.empty()) {
    ::unlink(tmp.path.c_str());
    throw FormatError(path, "flush failed: " + why);
  }
  publish(tmp.path, path, sync);
}

void writeFileAtomic(const fs::path& path, std::string_view text, FileSync sync) {
  writeFileAtomic(path, std::as_bytes(std::span<const char>(text.data(), text.size())), sync);
}

void writeViaTemporary(const fs::path& path, const std::function<void(const fs::path& tmp)>& write, FileSync sync) {
  makeParent(path);
  const TargetMode mode = targetMode(path);
  const Temporary tmp = createTemporary(path, mode, true);
  ::close(tmp.fd);
  try {
    write(tmp.path);
  } catch (...) {
    ::unlink(tmp.path.c_str());
    throw;
  }
  // The library had the name, not our descriptor: what it left there must be a plain file (not
  // a link put in its place), flushed, with the target's mode even if it made the file anew.
  const int fd = ::open(tmp.path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  struct stat st {};
  if (fd < 0 || ::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    const std::string why = fd < 0 ? errnoText() : "not a regular file";
    if (fd >= 0) ::close(fd);
    ::unlink(tmp.path.c_str());
    throw FormatError(path, "the temporary file written for it is gone or replaced (" + why + ")");
  }
  std::string why = mode.exists && ::fchmod(fd, mode.mode) != 0 ? "cannot set its mode: " + errnoText() : std::string();
  if (const std::string flushed = flushAndClose(fd, sync == FileSync::Now); why.empty() && !flushed.empty()) why = "flush failed: " + flushed;
  if (!why.empty()) {
    ::unlink(tmp.path.c_str());
    throw FormatError(path, why);
  }
  publish(tmp.path, path, sync);
}

void syncFileSystem(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw FormatError(path, std::string("cannot open to flush: ") + std::strerror(errno));
  const int rc = ::syncfs(fd);
  const std::string why = rc != 0 ? std::strerror(errno) : "";
  ::close(fd);
  if (rc != 0) throw FormatError(path, "flush failed: " + why);
}

}  // namespace hocap::io
