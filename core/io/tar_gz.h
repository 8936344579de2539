#pragma once
// Reads one member of a .tar.gz archive, for the real scanned meshes that Debian ships packed
// (libcgal-demo's data.tar.gz). Plain ustar only: enough for those archives, no extraction to disk.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace hocap::io {

// Throws FormatError naming the archive when it cannot be read or holds no such member.
std::vector<std::byte> readTarGzMember(const std::filesystem::path& archive, const std::string& member);

}  // namespace hocap::io
