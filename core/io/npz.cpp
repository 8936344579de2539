#include "io/npz.h"

#include <zip.h>

#include <algorithm>
#include <cstdint>
#include <ctime>
#include <memory>

#include "io/atomic_write.h"
#include "io/format_error.h"

namespace hocap::io {
namespace {

struct ZipCloser {
  void operator()(zip_t* z) const { zip_discard(z); }
};
struct ZipFileCloser {
  void operator()(zip_file_t* f) const { zip_fclose(f); }
};
struct SourceFree {
  void operator()(zip_source_t* s) const { zip_source_free(s); }
};

std::string zipErrorText(int code) {
  zip_error_t err;
  zip_error_init_with_code(&err, code);
  std::string text = zip_error_strerror(&err);
  zip_error_fini(&err);
  return text;
}

// The zip directory's sizes are claims of the file, not facts. Deflate cannot shrink data more
// than about 1032:1, so a member larger than that many times the archive is a lie; and no npz of
// a recording comes near the absolute bounds (a label file is ~0.3 MB, the handmarks a few MB).
constexpr std::uint64_t kDeflateRatio = 1032;
constexpr std::uint64_t kMaxNpzBytes = std::uint64_t{1} << 30;  // all members together, inflated
constexpr zip_int64_t kMaxMembers = 4096;
constexpr std::uint64_t kReadChunk = std::uint64_t{1} << 20;

// One member, read in chunks so that memory follows the bytes that really inflate, never the
// size the directory claims; more or fewer bytes than claimed is a corrupt archive.
std::vector<std::byte> readMember(zip_file_t* f, std::uint64_t claimed, const std::filesystem::path& path,
                                  const std::string& name) {
  std::vector<std::byte> bytes;
  for (;;) {
    const std::uint64_t have = bytes.size();
    // One byte past the claim is asked for, so that a member longer than it is noticed.
    const std::uint64_t want = std::min(kReadChunk, claimed - std::min(claimed, have) + 1);
    bytes.resize(static_cast<std::size_t>(have + want));
    const zip_int64_t n = zip_fread(f, bytes.data() + have, want);
    if (n < 0) throw FormatError(path, "npz member '" + name + "' is corrupt: " + zip_file_strerror(f));
    bytes.resize(static_cast<std::size_t>(have + static_cast<std::uint64_t>(n)));
    if (bytes.size() > claimed) throw FormatError(path, "npz member '" + name + "' holds more bytes than its directory entry says");
    if (n == 0) break;
  }
  if (bytes.size() != claimed)
    throw FormatError(path, "npz member '" + name + "' is truncated: " + std::to_string(bytes.size()) + " of " +
                                std::to_string(claimed) + " bytes");
  return bytes;
}

// Checks a member's directory entry against the archive before anything is read or allocated.
void checkMemberEntry(const zip_stat_t& st, std::uint64_t archiveBytes, std::uint64_t inflatedSoFar,
                      const std::filesystem::path& path, const std::string& name) {
  const auto bad = [&](const std::string& why) { return FormatError(path, "npz member '" + name + "' " + why); };
  if (!(st.valid & ZIP_STAT_SIZE) || !(st.valid & ZIP_STAT_COMP_SIZE) || !(st.valid & ZIP_STAT_COMP_METHOD))
    throw bad("has no sizes in the zip directory");
  if (st.comp_method != ZIP_CM_STORE && st.comp_method != ZIP_CM_DEFLATE)
    throw bad("is compressed with zip method " + std::to_string(st.comp_method) + "; numpy writes only stored or deflated members");
  if (st.comp_size > archiveBytes)
    throw bad("claims " + std::to_string(st.comp_size) + " compressed bytes, the archive has " + std::to_string(archiveBytes));
  if (st.comp_method == ZIP_CM_STORE && st.size != st.comp_size) throw bad("is stored, but its sizes differ");
  const std::uint64_t ratioBound = archiveBytes > kMaxNpzBytes / kDeflateRatio ? kMaxNpzBytes : archiveBytes * kDeflateRatio;
  if (st.size > ratioBound || st.size > kMaxNpzBytes - std::min(kMaxNpzBytes, inflatedSoFar))
    throw bad("claims " + std::to_string(st.size) + " bytes, more than " + std::to_string(archiveBytes) +
              " archive bytes can inflate to (or than the " + std::to_string(kMaxNpzBytes >> 20) + " MiB an npz may hold)");
}

}  // namespace

void NpzArchive::set(const std::string& key, NpyArray array) {
  for (auto& [k, v] : entries_) {
    if (k == key) {
      v = std::move(array);
      return;
    }
  }
  entries_.emplace_back(key, std::move(array));
}

const NpyArray* NpzArchive::find(const std::string& key) const {
  for (const auto& [k, v] : entries_)
    if (k == key) return &v;
  return nullptr;
}

const NpyArray& NpzArchive::at(const std::string& key, const std::string& source) const {
  if (const auto* a = find(key)) return *a;
  throw FormatError(source, "npz has no array '" + key + "'");
}

std::vector<std::string> NpzArchive::keys() const {
  std::vector<std::string> out;
  for (const auto& e : entries_) out.push_back(e.first);
  return out;
}

NpzArchive readNpz(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw FormatError(path, "file is missing");
  int code = 0;
  std::unique_ptr<zip_t, ZipCloser> z(zip_open(path.c_str(), ZIP_RDONLY | ZIP_CHECKCONS, &code));
  if (!z) throw FormatError(path, "not a readable npz (zip) archive: " + zipErrorText(code));
  NpzArchive archive;
  std::error_code sizeError;
  const std::uint64_t archiveBytes = std::filesystem::file_size(path, sizeError);
  if (sizeError) throw FormatError(path, "cannot be read: " + sizeError.message());
  const zip_int64_t count = zip_get_num_entries(z.get(), 0);
  if (count < 0 || count > kMaxMembers)
    throw FormatError(path, "npz has " + std::to_string(count) + " members; at most " + std::to_string(kMaxMembers) + " are read");
  std::uint64_t inflated = 0;  // all members together: overlapping entries cannot multiply one member's bytes
  for (zip_int64_t i = 0; i < count; ++i) {
    zip_stat_t st;
    zip_stat_init(&st);
    if (zip_stat_index(z.get(), static_cast<zip_uint64_t>(i), 0, &st) != 0 || !(st.valid & ZIP_STAT_NAME) || !st.name)
      throw FormatError(path, std::string("npz member cannot be read: ") + zip_strerror(z.get()));
    std::string name = st.name;
    checkMemberEntry(st, archiveBytes, inflated, path, name);
    std::unique_ptr<zip_file_t, ZipFileCloser> f(zip_fopen_index(z.get(), static_cast<zip_uint64_t>(i), 0));
    if (!f) throw FormatError(path, "npz member '" + name + "' cannot be opened: " + zip_strerror(z.get()));
    const std::vector<std::byte> bytes = readMember(f.get(), st.size, path, name);
    inflated += bytes.size();
    if (name.ends_with(".npy")) name.resize(name.size() - 4);
    archive.set(name, parseNpy(bytes, path.string() + ":" + name));
  }
  return archive;
}

std::vector<std::byte> serializeNpz(const NpzArchive& archive, NpzCompression compression) {
  zip_error_t err;
  zip_error_init(&err);
  std::unique_ptr<zip_source_t, SourceFree> memory(zip_source_buffer_create(nullptr, 0, 0, &err));
  if (!memory) throw std::runtime_error("npz: cannot create an in-memory archive");
  zip_source_keep(memory.get());  // the archive's close must not free the buffer we read back
  zip_t* z = zip_open_from_source(memory.get(), ZIP_TRUNCATE, &err);
  if (!z) throw std::runtime_error(std::string("npz: ") + zip_error_strerror(&err));
  // The DOS epoch, as a fixed stamp: identical inputs give identical archives.
  std::tm epoch{};
  epoch.tm_year = 80;
  epoch.tm_mday = 1;
  const std::time_t stamp = std::mktime(&epoch);
  // libzip reads buffer sources only at zip_close: the serialized members live until then.
  std::vector<std::vector<std::byte>> members;
  members.reserve(archive.entries().size());
  for (const auto& [key, array] : archive.entries()) {
    const auto& bytes = members.emplace_back(serializeNpy(array));
    zip_source_t* src = zip_source_buffer(z, bytes.data(), bytes.size(), 0);
    const zip_int64_t idx = zip_file_add(z, (key + ".npy").c_str(), src, ZIP_FL_OVERWRITE | ZIP_FL_ENC_UTF_8);
    if (idx < 0) {
      zip_source_free(src);
      zip_discard(z);
      throw std::runtime_error("npz: cannot add '" + key + "'");
    }
    zip_set_file_compression(z, static_cast<zip_uint64_t>(idx),
                             compression == NpzCompression::Deflated ? ZIP_CM_DEFLATE : ZIP_CM_STORE, 0);
    zip_file_set_mtime(z, static_cast<zip_uint64_t>(idx), stamp, 0);
  }
  if (zip_close(z) != 0) {
    const std::string why = zip_strerror(z);
    zip_discard(z);
    throw std::runtime_error("npz: cannot finish the archive: " + why);
  }
  zip_stat_t st;
  if (zip_source_stat(memory.get(), &st) != 0 || zip_source_open(memory.get()) != 0)
    throw std::runtime_error("npz: cannot read back the archive");
  std::vector<std::byte> out(st.size);
  const auto n = zip_source_read(memory.get(), out.data(), st.size);
  zip_source_close(memory.get());
  if (n < 0 || static_cast<zip_uint64_t>(n) != st.size) throw std::runtime_error("npz: short read of the archive");
  return out;
}

void writeNpz(const std::filesystem::path& path, const NpzArchive& archive, NpzCompression compression) {
  writeFileAtomic(path, serializeNpz(archive, compression));
}

}  // namespace hocap::io
