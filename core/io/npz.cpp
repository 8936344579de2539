#include "io/npz.h"

#include <zip.h>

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
  const zip_int64_t count = zip_get_num_entries(z.get(), 0);
  for (zip_int64_t i = 0; i < count; ++i) {
    zip_stat_t st;
    if (zip_stat_index(z.get(), static_cast<zip_uint64_t>(i), 0, &st) != 0)
      throw FormatError(path, std::string("npz member cannot be read: ") + zip_strerror(z.get()));
    std::string name = st.name;
    std::unique_ptr<zip_file_t, ZipFileCloser> f(zip_fopen_index(z.get(), static_cast<zip_uint64_t>(i), 0));
    if (!f) throw FormatError(path, "npz member '" + name + "' cannot be opened: " + zip_strerror(z.get()));
    std::vector<std::byte> bytes(st.size);
    zip_int64_t got = 0;
    while (static_cast<zip_uint64_t>(got) < st.size) {
      const auto n = zip_fread(f.get(), bytes.data() + got, st.size - static_cast<zip_uint64_t>(got));
      if (n <= 0) throw FormatError(path, "npz member '" + name + "' is truncated or corrupt");
      got += n;
    }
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
