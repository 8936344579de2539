#pragma once
// Every file Studio writes goes through here: the bytes land in a temporary file beside the
// target, are flushed to disk, and only then renamed over it. A crash or a full disk leaves
// either the old file or the new one, never half of one.
#include <cstddef>
#include <filesystem>
#include <span>
#include <string_view>

namespace hocap::io {

// Later: no flush before the rename, for bulk writers (an import writes hundreds of images a
// second) that flush the whole file system at their checkpoints with syncFileSystem().
enum class FileSync { Now, Later };

void writeFileAtomic(const std::filesystem::path& path, std::span<const std::byte> bytes, FileSync sync = FileSync::Now);
void writeFileAtomic(const std::filesystem::path& path, std::string_view text, FileSync sync = FileSync::Now);
// Flushes every file written on the file system that holds `path` (syncfs). Throws FormatError.
void syncFileSystem(const std::filesystem::path& path);

}  // namespace hocap::io
