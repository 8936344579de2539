#include "io/atomic_write.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <string>

#include "io/format_error.h"

namespace hocap::io {
namespace {

std::filesystem::path temporaryPathFor(const std::filesystem::path& path) {
  // pid + counter keeps two writers (threads or processes) of one target apart.
  static std::atomic<unsigned> counter{0};
  auto name = "." + path.filename().string() + ".tmp." + std::to_string(::getpid()) + "." +
              std::to_string(counter++);
  return path.parent_path() / name;
}

}  // namespace

void writeFileAtomic(const std::filesystem::path& path, std::span<const std::byte> bytes, FileSync sync) {
  if (path.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(path.parent_path(), ec);
    if (ec) throw FormatError(path, "cannot create folder: " + ec.message());
  }
  const auto tmp = temporaryPathFor(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw FormatError(path, std::string("cannot create temporary file: ") + std::strerror(errno));
  const auto* p = reinterpret_cast<const char*>(bytes.data());
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = std::strerror(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      throw FormatError(path, "write failed: " + why);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if ((sync == FileSync::Now && ::fsync(fd) != 0) || ::close(fd) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw FormatError(path, "flush failed: " + why);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw FormatError(path, "rename failed: " + why);
  }
}

void writeFileAtomic(const std::filesystem::path& path, std::string_view text, FileSync sync) {
  writeFileAtomic(path, std::as_bytes(std::span<const char>(text.data(), text.size())), sync);
}

void syncFileSystem(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw FormatError(path, std::string("cannot open to flush: ") + std::strerror(errno));
  const int rc = ::syncfs(fd);
  const std::string why = rc != 0 ? std::strerror(errno) : "";
  ::close(fd);
  if (rc != 0) throw FormatError(path, "flush failed: " + why);
}

}  // namespace hocap::io
