#pragma once
// Every file Studio writes goes through here: the bytes land in a temporary file beside the
// target, are flushed to disk, and only then renamed over it; the folder is flushed after the
// rename. A crash or a full disk leaves either the old file or the new one, never half of one.
//
// The temporary's name carries 64 random bits and it is created with O_EXCL|O_NOFOLLOW, so a
// file or a symbolic link planted beside the target is never written through. A target that
// exists keeps its permission bits (a 0600 file stays 0600); a new one gets 0644 less the umask.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <span>
#include <string_view>

namespace hocap::io {

// Later: no flush before the rename, for bulk writers (an import writes hundreds of images a
// second) that flush the whole file system at their checkpoints with syncFileSystem().
enum class FileSync { Now, Later };

void writeFileAtomic(const std::filesystem::path& path, std::span<const std::byte> bytes, FileSync sync = FileSync::Now);
void writeFileAtomic(const std::filesystem::path& path, std::string_view text, FileSync sync = FileSync::Now);

// For a library that writes only to a path it is given (cv::VideoWriter, cv::imwrite): `write`
// gets a fresh temporary path beside `path` with the same extension (libraries choose the
// format by it), already created empty; once it returns, the file is flushed and renamed over
// `path` as writeFileAtomic does. If `write` throws, the temporary is removed and the exception
// goes on; `path` is untouched. Throws FormatError naming `path` for a failed create or rename.
void writeViaTemporary(const std::filesystem::path& path, const std::function<void(const std::filesystem::path& tmp)>& write,
                       FileSync sync = FileSync::Now);

// Flushes every file written on the file system that holds `path` (syncfs). Throws FormatError.
void syncFileSystem(const std::filesystem::path& path);

}  // namespace hocap::io
