#pragma once
// Every file Studio writes goes through here: the bytes land in a temporary file beside the
// target, are flushed to disk, and only then renamed over it. A crash or a full disk leaves
// either the old file or the new one, never half of one.
#include <cstddef>
#include <filesystem>
#include <span>
#include <string_view>

namespace hocap::io {

void writeFileAtomic(const std::filesystem::path& path, std::span<const std::byte> bytes);
void writeFileAtomic(const std::filesystem::path& path, std::string_view text);

}  // namespace hocap::io
