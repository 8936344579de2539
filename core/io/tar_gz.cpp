#include "io/tar_gz.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>

#include "io/format_error.h"

namespace hocap::io {
namespace {

constexpr std::size_t kBlock = 512;
// The sizes in tar headers are claims of the file. Deflate cannot shrink data more than about
// 1032:1, so members claiming more than that many times the archive are lies; and the archives
// read here (Debian's CGAL data, 47 MB unpacked) stay far below the absolute bounds.
constexpr std::uint64_t kDeflateRatio = 1032;
constexpr std::uint64_t kMaxMemberBytes = std::uint64_t{256} << 20;
constexpr std::uint64_t kMaxArchiveBytes = std::uint64_t{1} << 30;
constexpr unsigned kReadChunk = 1u << 20;

// A ustar number: octal digits, led by spaces, ended by spaces or NULs. GNU's base-256 form
// (first byte 0x80) only serves members of 8 GiB and more, beyond anything read here: refused.
std::optional<std::uint64_t> octalField(const char* field, std::size_t width) {
  std::size_t i = 0;
  while (i < width && field[i] == ' ') ++i;
  std::uint64_t v = 0;
  std::size_t digits = 0;
  for (; i < width && field[i] >= '0' && field[i] <= '7'; ++i, ++digits) {
    if (v > (std::numeric_limits<std::uint64_t>::max() >> 3)) return std::nullopt;
    v = v * 8 + static_cast<std::uint64_t>(field[i] - '0');
  }
  for (; i < width; ++i)
    if (field[i] != ' ' && field[i] != '\0') return std::nullopt;
  if (digits == 0) return std::nullopt;
  return v;
}

// The header's checksum: the sum of its bytes with the checksum field read as spaces. Tells a
// tar header from any other 512 bytes, before the sizes in it are believed.
bool checksumMatches(const std::array<char, kBlock>& header) {
  const auto stored = octalField(header.data() + 148, 8);
  if (!stored) return false;
  std::uint64_t sum = 0;
  for (std::size_t i = 0; i < kBlock; ++i)
    sum += (i >= 148 && i < 156) ? static_cast<unsigned char>(' ') : static_cast<unsigned char>(header[i]);
  return sum == *stored;
}

class TarGzReader {
 public:
  explicit TarGzReader(const std::filesystem::path& archive) : archive_(archive), gz_(nullptr, &gzclose) {
    std::error_code ec;
    const std::uint64_t packed = std::filesystem::file_size(archive, ec);
    if (ec) throw FormatError(archive, "cannot be read: " + ec.message());
    limit_ = packed > kMaxArchiveBytes / kDeflateRatio ? kMaxArchiveBytes : std::max<std::uint64_t>(packed * kDeflateRatio, kBlock * 64);
    gz_.reset(gzopen(archive.c_str(), "rb"));
    if (!gz_) throw FormatError(archive, "cannot be opened");
    gzbuffer(gz_.get(), 1 << 17);
  }

  // False at the end of the data; a partial block or a gzip error is a damaged archive.
  bool readHeader(std::array<char, kBlock>& header) {
    const int n = gzread(gz_.get(), header.data(), kBlock);
    if (n == 0) return false;
    if (n < 0) corrupt();
    if (static_cast<std::size_t>(n) != kBlock) throw FormatError(archive_, "archive is truncated inside a header");
    offset_ += kBlock;
    return true;
  }

  // Accounts for `bytes` more of the archive before they are read or skipped.
  void claim(std::uint64_t bytes, const std::string& name) {
    if (bytes > limit_ - std::min(limit_, offset_))
      throw FormatError(archive_, "member '" + name + "' claims " + std::to_string(bytes) + " bytes, more than the archive can hold");
  }

  std::vector<std::byte> readData(std::uint64_t size, std::uint64_t padded, const std::string& name) {
    claim(padded, name);
    // In chunks, so that memory follows the bytes that really inflate.
    std::vector<std::byte> data;
    while (data.size() < padded) {
      const auto want = static_cast<unsigned>(std::min<std::uint64_t>(kReadChunk, padded - data.size()));
      const std::size_t have = data.size();
      data.resize(have + want);
      const int n = gzread(gz_.get(), data.data() + have, want);
      if (n < 0) corrupt();
      if (static_cast<unsigned>(n) != want) throw FormatError(archive_, "member '" + name + "' is truncated");
    }
    offset_ += padded;
    data.resize(static_cast<std::size_t>(size));
    return data;
  }

  void skip(std::uint64_t padded, const std::string& name) {
    claim(padded, name);
    if (padded == 0) return;
    offset_ += padded;
    if (gzseek(gz_.get(), static_cast<z_off_t>(offset_), SEEK_SET) < 0) corrupt();
  }

  [[noreturn]] void corrupt() const {
    int code = 0;
    const char* why = gzerror(gz_.get(), &code);
    throw FormatError(archive_, std::string("archive is corrupt: ") + (why && *why ? why : "gzip error"));
  }

 private:
  const std::filesystem::path& archive_;
  std::unique_ptr<gzFile_s, decltype(&gzclose)> gz_;
  std::uint64_t limit_ = 0;   // bytes of tar the archive may unpack to
  std::uint64_t offset_ = 0;  // bytes of tar read or skipped so far
};

}  // namespace

std::vector<std::byte> readTarGzMember(const std::filesystem::path& archive, const std::string& member) {
  if (!std::filesystem::exists(archive)) throw FormatError(archive, "archive is missing");
  TarGzReader tar(archive);
  std::array<char, kBlock> header;
  while (tar.readHeader(header)) {
    if (header[0] == '\0') break;  // end-of-archive blocks
    if (!checksumMatches(header)) throw FormatError(archive, "archive has a damaged header (not a tar, or corrupt)");
    std::string name(header.data(), strnlen(header.data(), 100));
    const std::string prefix(header.data() + 345, strnlen(header.data() + 345, 155));
    if (!prefix.empty()) name = prefix + "/" + name;
    const auto size = octalField(header.data() + 124, 12);
    if (!size) throw FormatError(archive, "member '" + name + "' has a malformed size field");
    if (*size > kMaxArchiveBytes)
      throw FormatError(archive, "member '" + name + "' claims " + std::to_string(*size) + " bytes, more than the archive can hold");
    const std::uint64_t padded = (*size + kBlock - 1) / kBlock * kBlock;
    const bool match = name == member || (name.starts_with("./") && name.substr(2) == member);
    if (match && (header[156] == '0' || header[156] == '\0')) {
      if (*size > kMaxMemberBytes)
        throw FormatError(archive, "member '" + name + "' claims " + std::to_string(*size) + " bytes; at most " +
                                       std::to_string(kMaxMemberBytes >> 20) + " MiB are read");
      return tar.readData(*size, padded, member);
    }
    tar.skip(padded, name);
  }
  throw FormatError(archive, "archive has no member '" + member + "'");
}

}  // namespace hocap::io
