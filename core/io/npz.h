#pragma once
// NumPy's .npz: a zip archive of .npy members ("key.npy"). numpy.savez stores the members,
// numpy.savez_compressed deflates them; both are read. Members keep their order, since the
// HO-Cap label files are compared key by key with the toolkit's.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "io/npy.h"

namespace hocap::io {

class NpzArchive {
 public:
  void set(const std::string& key, NpyArray array);  // replaces or appends
  const NpyArray* find(const std::string& key) const;
  // Throws FormatError naming `source` and the key when absent.
  const NpyArray& at(const std::string& key, const std::string& source = "npz") const;
  std::vector<std::string> keys() const;
  const std::vector<std::pair<std::string, NpyArray>>& entries() const { return entries_; }

 private:
  std::vector<std::pair<std::string, NpyArray>> entries_;
};

enum class NpzCompression { Stored, Deflated };

NpzArchive readNpz(const std::filesystem::path& path);
// Members get a fixed timestamp so the same arrays always give the same bytes.
std::vector<std::byte> serializeNpz(const NpzArchive& archive, NpzCompression compression);
void writeNpz(const std::filesystem::path& path, const NpzArchive& archive,
              NpzCompression compression = NpzCompression::Deflated);

}  // namespace hocap::io
