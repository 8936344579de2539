#include "io/tar_gz.h"

#include <zlib.h>

#include <array>
#include <cstring>
#include <memory>

#include "io/format_error.h"

namespace hocap::io {

std::vector<std::byte> readTarGzMember(const std::filesystem::path& archive, const std::string& member) {
  if (!std::filesystem::exists(archive)) throw FormatError(archive, "archive is missing");
  std::unique_ptr<gzFile_s, decltype(&gzclose)> gz(gzopen(archive.c_str(), "rb"), &gzclose);
  if (!gz) throw FormatError(archive, "cannot be opened");
  gzbuffer(gz.get(), 1 << 17);
  std::array<char, 512> header;
  auto readBlock = [&](void* dst, unsigned n) { return gzread(gz.get(), dst, n) == static_cast<int>(n); };
  while (readBlock(header.data(), 512)) {
    if (header[0] == '\0') break;  // end-of-archive blocks
    std::string name(header.data(), strnlen(header.data(), 100));
    const std::string prefix(header.data() + 345, strnlen(header.data() + 345, 155));
    if (!prefix.empty()) name = prefix + "/" + name;
    const std::size_t size = std::strtoull(std::string(header.data() + 124, 12).c_str(), nullptr, 8);
    const std::size_t padded = (size + 511) / 512 * 512;
    const bool match = name == member || (name.starts_with("./") && name.substr(2) == member);
    if (match && (header[156] == '0' || header[156] == '\0')) {
      std::vector<std::byte> data(padded);
      if (padded && !readBlock(data.data(), static_cast<unsigned>(padded))) throw FormatError(archive, "member '" + member + "' is truncated");
      data.resize(size);
      return data;
    }
    if (padded && gzseek(gz.get(), static_cast<z_off_t>(padded), SEEK_CUR) < 0) throw FormatError(archive, "archive is truncated or corrupt");
  }
  throw FormatError(archive, "archive has no member '" + member + "'");
}

}  // namespace hocap::io
