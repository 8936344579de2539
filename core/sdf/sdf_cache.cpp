// The on-disk cache of baked grids. File layout (little-endian):
//   "HOCAPSDF" u32 version | u64 mesh hash | f64 voxel, margin, band, open limit (the
//   options) | u32 sign option | u32 is_signed | f64 origin[3], f64 grid voxel | i32 dims[3] |
//   u64 count | f32 values[count] |
//   u64 FNV-1a of all the bytes before it.
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <optional>
#include <vector>

#include "io/atomic_write.h"
#include "io/format_error.h"
#include "sdf/sdf_bake.h"

namespace hocap::sdf {
namespace {

constexpr char kMagic[8] = {'H', 'O', 'C', 'A', 'P', 'S', 'D', 'F'};
constexpr std::uint32_t kVersion = 2;  // 2: the sign option and is_signed
constexpr std::size_t kHeaderBytes = 8 + 4 + 8 + 4 * 8 + 2 * 4 + 4 * 8 + 3 * 4 + 8;

std::uint64_t fnv1a(const void* data, std::size_t n, std::uint64_t h = 0xcbf29ce484222325ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

std::uint64_t meshHashValue(const io::TriangleMesh& mesh) {
  // The counts first, so that moving bytes between the two arrays changes the hash.
  const std::uint64_t counts[2] = {mesh.vertices.size(), mesh.faces.size()};
  std::uint64_t h = fnv1a(counts, sizeof counts);
  static_assert(sizeof(Eigen::Vector3f) == 12 && sizeof(Eigen::Vector3i) == 12);
  h = fnv1a(mesh.vertices.data(), mesh.vertices.size() * sizeof(Eigen::Vector3f), h);
  return fnv1a(mesh.faces.data(), mesh.faces.size() * sizeof(Eigen::Vector3i), h);
}

class Writer {
 public:
  template <typename T>
  void put(const T& v) { append(&v, sizeof v); }
  void append(const void* p, std::size_t n) {
    const auto* b = static_cast<const std::byte*>(p);
    bytes.insert(bytes.end(), b, b + n);
  }
  std::vector<std::byte> bytes;
};

class Reader {
 public:
  explicit Reader(const std::vector<std::byte>& b) : bytes_(b) {}
  template <typename T>
  T get() {
    T v{};
    std::memcpy(&v, bytes_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  std::size_t pos() const { return pos_; }

 private:
  const std::vector<std::byte>& bytes_;
  std::size_t pos_ = 0;
};

std::vector<std::byte> serialize(const SdfGrid& g, std::uint64_t meshHash, const BakeOptions& o) {
  Writer w;
  w.append(kMagic, sizeof kMagic);
  w.put(kVersion);
  w.put(meshHash);
  w.put(o.voxel);
  w.put(o.margin);
  w.put(o.band);
  w.put(o.open_limit);
  w.put(static_cast<std::uint32_t>(o.sign));
  w.put(static_cast<std::uint32_t>(g.is_signed));
  for (int a = 0; a < 3; ++a) w.put(g.origin[a]);
  w.put(g.voxel);
  for (int a = 0; a < 3; ++a) w.put(static_cast<std::int32_t>(g.dims[a]));
  w.put(static_cast<std::uint64_t>(g.values.size()));
  w.append(g.values.data(), g.values.size() * sizeof(float));
  w.put(fnv1a(w.bytes.data(), w.bytes.size()));
  return std::move(w.bytes);
}

// Any mismatch means "not usable": the caller rebakes.
std::optional<SdfGrid> parse(const std::vector<std::byte>& bytes, std::uint64_t meshHash, const BakeOptions& o) {
  if (bytes.size() < kHeaderBytes + 8 || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) return std::nullopt;
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + bytes.size() - 8, 8);
  if (stored != fnv1a(bytes.data(), bytes.size() - 8)) return std::nullopt;
  Reader r(bytes);
  r.get<std::array<char, 8>>();
  if (r.get<std::uint32_t>() != kVersion || r.get<std::uint64_t>() != meshHash) return std::nullopt;
  // Bitwise equal options: the file name rounds them, the header does not.
  const double voxel = r.get<double>(), margin = r.get<double>(), band = r.get<double>(), openLimit = r.get<double>();
  if (std::memcmp(&voxel, &o.voxel, 8) != 0 || std::memcmp(&margin, &o.margin, 8) != 0 ||
      std::memcmp(&band, &o.band, 8) != 0 || std::memcmp(&openLimit, &o.open_limit, 8) != 0)
    return std::nullopt;
  if (r.get<std::uint32_t>() != static_cast<std::uint32_t>(o.sign)) return std::nullopt;
  SdfGrid g;
  const auto isSigned = r.get<std::uint32_t>();
  if (isSigned > 1) return std::nullopt;
  g.is_signed = isSigned == 1;
  for (int a = 0; a < 3; ++a) g.origin[a] = r.get<double>();
  g.voxel = r.get<double>();
  std::uint64_t nodes = 1;
  for (int a = 0; a < 3; ++a) {
    g.dims[a] = r.get<std::int32_t>();
    if (g.dims[a] < 2 || g.dims[a] > (1 << 20)) return std::nullopt;
    nodes *= static_cast<std::uint64_t>(g.dims[a]);
  }
  const auto count = r.get<std::uint64_t>();
  if (count != nodes || !(g.voxel > 0) || bytes.size() != kHeaderBytes + count * sizeof(float) + 8)
    return std::nullopt;
  g.values.resize(count);
  std::memcpy(g.values.data(), bytes.data() + r.pos(), count * sizeof(float));
  return g;
}

std::optional<std::vector<std::byte>> readAll(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::vector<char> chars((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return std::nullopt;
  std::vector<std::byte> bytes(chars.size());
  if (!chars.empty()) std::memcpy(bytes.data(), chars.data(), chars.size());
  return bytes;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

std::string meshContentHash(const io::TriangleMesh& mesh) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(meshHashValue(mesh)));
  return buf;
}

std::filesystem::path sdfCachePath(const io::TriangleMesh& mesh, const BakeOptions& options,
                                   const std::filesystem::path& cacheDir) {
  return cacheDir / (meshContentHash(mesh) + "_v" + number(options.voxel) + "_m" + number(options.margin) + "_b" +
                     number(options.band) + "_s" + std::to_string(static_cast<int>(options.sign)) + "_o" + number(options.open_limit) + ".sdf");
}

SdfGrid loadOrBakeSdf(const io::TriangleMesh& mesh, const BakeOptions& options,
                      const std::filesystem::path& cacheDir) {
  const auto path = sdfCachePath(mesh, options, cacheDir);
  const std::uint64_t hash = meshHashValue(mesh);
  if (const auto bytes = readAll(path))
    if (auto grid = parse(*bytes, hash, options)) return std::move(*grid);
  SdfGrid grid = bakeSdf(mesh, options);
  try {
    io::writeFileAtomic(path, serialize(grid, hash, options));
  } catch (const io::FormatError&) {
    // A read-only or full cache folder: the grid is still right, the next run bakes again.
  }
  return grid;
}

}  // namespace hocap::sdf
