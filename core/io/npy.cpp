#include "io/npy.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <stdexcept>
#include <sstream>

#include "io/atomic_write.h"
#include "io/format_error.h"

namespace hocap::io {
namespace {

constexpr char kMagic[] = "\x93NUMPY";
constexpr std::size_t kMagicLen = 6;
constexpr std::size_t kAlign = 64;         // numpy >= 1.22 pads headers to 64 bytes
constexpr std::size_t kGrowthDigits = 21;  // numpy leaves room to grow the first axis in place
// numpy's own limits: NPY_MAXDIMS is 64 since numpy 2 (32 before), an item size fits an int.
// Anything beyond is no numpy file, and bounding it keeps every product below in range.
constexpr std::size_t kMaxDims = 64;
constexpr std::size_t kMaxItemsize = std::numeric_limits<std::int32_t>::max();

[[noreturn]] void fail(const std::string& source, const std::string& what) {
  throw FormatError(source, what);
}

char kindChar(DType t) {
  switch (t) {
    case DType::Bool: return 'b';
    case DType::Int8: case DType::Int16: case DType::Int32: case DType::Int64: return 'i';
    case DType::UInt8: case DType::UInt16: case DType::UInt32: case DType::UInt64: return 'u';
    case DType::Float16: case DType::Float32: case DType::Float64: return 'f';
    case DType::Unicode: return 'U';
  }
  return '?';
}

bool typeFromKind(char kind, std::size_t size, DType& out) {
  switch (kind) {
    case 'b': if (size == 1) { out = DType::Bool; return true; } return false;
    case 'i':
      switch (size) { case 1: out = DType::Int8; return true; case 2: out = DType::Int16; return true;
                      case 4: out = DType::Int32; return true; case 8: out = DType::Int64; return true; }
      return false;
    case 'u':
      switch (size) { case 1: out = DType::UInt8; return true; case 2: out = DType::UInt16; return true;
                      case 4: out = DType::UInt32; return true; case 8: out = DType::UInt64; return true; }
      return false;
    case 'f':
      switch (size) { case 2: out = DType::Float16; return true; case 4: out = DType::Float32; return true;
                      case 8: out = DType::Float64; return true; }
      return false;
    case 'U': out = DType::Unicode; return true;
    default: return false;
  }
}

// The header is a Python dict literal; only the three keys numpy writes are read.
std::string_view valueAfterKey(std::string_view header, std::string_view key, const std::string& source) {
  const std::string quoted1 = "'" + std::string(key) + "'";
  const std::string quoted2 = "\"" + std::string(key) + "\"";
  auto pos = header.find(quoted1);
  std::size_t klen = quoted1.size();
  if (pos == std::string_view::npos) { pos = header.find(quoted2); klen = quoted2.size(); }
  if (pos == std::string_view::npos) fail(source, "npy header has no '" + std::string(key) + "' entry");
  pos = header.find(':', pos + klen);
  if (pos == std::string_view::npos) fail(source, "npy header is malformed near '" + std::string(key) + "'");
  ++pos;
  while (pos < header.size() && header[pos] == ' ') ++pos;
  return header.substr(pos);
}

// The element count of `shape`, or nothing when it does not fit in a size_t.
std::optional<std::size_t> elementCount(const std::vector<std::size_t>& shape) {
  std::size_t n = 1;
  for (auto d : shape) {
    if (d != 0 && n > std::numeric_limits<std::size_t>::max() / d) return std::nullopt;
    n *= d;
  }
  return n;
}

// Bytes the data of `h` takes; a product that wraps around would let a huge array pass as an
// empty one (a '<U2305843009213693952' of 2 items "needs" 0 bytes).
std::size_t dataBytes(const NpyHeader& h, const std::string& source) {
  const auto n = elementCount(h.shape);
  if (!n || (h.itemsize != 0 && *n > std::numeric_limits<std::size_t>::max() / h.itemsize))
    fail(source, "npy shape " + NpyArray{h.dtype, h.itemsize, h.shape, {}}.shapeString() + " of " +
                     dtypeName(h.dtype, h.itemsize) + " is too large");
  return *n * h.itemsize;
}

NpyHeader parseHeaderText(std::string_view header, const std::string& source) {
  NpyHeader h;
  // descr
  auto d = valueAfterKey(header, "descr", source);
  if (d.empty() || (d[0] != '\'' && d[0] != '"')) fail(source, "npy dtype is structured or malformed; only plain dtypes are supported");
  const char q = d[0];
  const auto end = d.find(q, 1);
  if (end == std::string_view::npos) fail(source, "npy header is malformed (descr)");
  const std::string descr(d.substr(1, end - 1));
  if (descr.size() < 2) fail(source, "npy dtype '" + descr + "' is not understood");
  const char order = descr[0];
  std::size_t pos = 0;
  if (order == '<' || order == '>' || order == '|' || order == '=') pos = 1;
  if (order == '>') fail(source, "npy dtype '" + descr + "' is big-endian; only little-endian files are supported");
  const char kind = descr[pos];
  std::size_t count = 0;
  const auto* first = descr.data() + pos + 1;
  const auto* last = descr.data() + descr.size();
  auto [ptr, ec] = std::from_chars(first, last, count);
  if (ec != std::errc() || ptr != last) fail(source, "npy dtype '" + descr + "' is not understood");
  if (!typeFromKind(kind, count, h.dtype)) fail(source, "npy dtype '" + descr + "' is not supported");
  // '<U0' has no room for a character: numpy never writes it for an array.
  if (count == 0) fail(source, "npy dtype '" + descr + "' has item size 0");
  if (count > (h.dtype == DType::Unicode ? kMaxItemsize / 4 : kMaxItemsize))
    fail(source, "npy dtype '" + descr + "' is larger than numpy allows");
  h.itemsize = h.dtype == DType::Unicode ? count * 4 : count;
  // fortran_order
  auto f = valueAfterKey(header, "fortran_order", source);
  if (f.starts_with("True")) h.fortranOrder = true;
  else if (f.starts_with("False")) h.fortranOrder = false;
  else fail(source, "npy header is malformed (fortran_order)");
  // shape
  auto s = valueAfterKey(header, "shape", source);
  if (s.empty() || s[0] != '(') fail(source, "npy header is malformed (shape)");
  const auto close = s.find(')');
  if (close == std::string_view::npos) fail(source, "npy header is malformed (shape)");
  std::string_view dims = s.substr(1, close - 1);
  while (!dims.empty()) {
    while (!dims.empty() && (dims[0] == ' ' || dims[0] == ',')) dims.remove_prefix(1);
    if (dims.empty()) break;
    std::size_t v = 0;
    auto [p, e] = std::from_chars(dims.data(), dims.data() + dims.size(), v);
    if (e != std::errc()) fail(source, "npy header is malformed (shape)");
    if (h.shape.size() == kMaxDims) fail(source, "npy shape has more than " + std::to_string(kMaxDims) + " dimensions");
    h.shape.push_back(v);
    dims.remove_prefix(static_cast<std::size_t>(p - dims.data()));
    while (!dims.empty() && dims[0] == 'L') dims.remove_prefix(1);  // Python 2 longs
  }
  return h;
}

// Fortran order to C order, for any element size; `src` holds exactly the elements of `shape`
// (so no stride below overflows).
std::vector<std::byte> fortranToC(std::span<const std::byte> src, const std::vector<std::size_t>& shape, std::size_t item) {
  const auto count = elementCount(shape);
  if (item == 0 || !count || src.size() / item != *count || src.size() % item != 0)
    throw std::invalid_argument("npy: Fortran-order data does not match its shape");
  const std::size_t n = *count;
  std::vector<std::byte> out(src.size());
  const std::size_t nd = shape.size();
  std::vector<std::size_t> idx(nd, 0);
  std::vector<std::size_t> fstride(nd, 1);
  for (std::size_t k = 1; k < nd; ++k) fstride[k] = fstride[k - 1] * shape[k - 1];
  for (std::size_t c = 0; c < n; ++c) {
    std::size_t off = 0;
    for (std::size_t k = 0; k < nd; ++k) off += idx[k] * fstride[k];
    std::memcpy(out.data() + c * item, src.data() + off * item, item);
    for (std::size_t k = nd; k-- > 0;) {
      if (++idx[k] < shape[k]) break;
      idx[k] = 0;
    }
  }
  return out;
}

float halfToFloat(std::uint16_t h) {
  const std::uint32_t sign = (h >> 15) & 1u, exp = (h >> 10) & 0x1Fu, mant = h & 0x3FFu;
  float v;
  if (exp == 0) v = std::ldexp(static_cast<float>(mant), -24);
  else if (exp == 31) v = mant ? std::numeric_limits<float>::quiet_NaN() : std::numeric_limits<float>::infinity();
  else v = std::ldexp(static_cast<float>(mant | 0x400u), static_cast<int>(exp) - 25);
  return sign ? -v : v;
}

void appendUtf8(std::string& out, char32_t c) {
  if (c < 0x80) out += static_cast<char>(c);
  else if (c < 0x800) { out += static_cast<char>(0xC0 | (c >> 6)); out += static_cast<char>(0x80 | (c & 0x3F)); }
  else if (c < 0x10000) { out += static_cast<char>(0xE0 | (c >> 12)); out += static_cast<char>(0x80 | ((c >> 6) & 0x3F)); out += static_cast<char>(0x80 | (c & 0x3F)); }
  else { out += static_cast<char>(0xF0 | (c >> 18)); out += static_cast<char>(0x80 | ((c >> 12) & 0x3F)); out += static_cast<char>(0x80 | ((c >> 6) & 0x3F)); out += static_cast<char>(0x80 | (c & 0x3F)); }
}

std::u32string decodeUtf8(const std::string& s) {
  std::u32string out;
  for (std::size_t i = 0; i < s.size();) {
    const auto b = static_cast<unsigned char>(s[i]);
    char32_t c; std::size_t len;
    if (b < 0x80) { c = b; len = 1; }
    else if ((b >> 5) == 6) { c = b & 0x1F; len = 2; }
    else if ((b >> 4) == 14) { c = b & 0x0F; len = 3; }
    else { c = b & 0x07; len = 4; }
    for (std::size_t k = 1; k < len && i + k < s.size(); ++k) c = (c << 6) | (static_cast<unsigned char>(s[i + k]) & 0x3F);
    out += c;
    i += len;
  }
  return out;
}

}  // namespace

std::string dtypeName(DType type, std::size_t itemsize) {
  const std::size_t n = type == DType::Unicode ? itemsize / 4 : itemsize;
  return std::string(1, kindChar(type)) + std::to_string(n);
}

std::size_t NpyArray::size() const {
  const auto n = elementCount(shape);
  if (!n) throw std::length_error("array shape " + shapeString() + " has more elements than memory can address");
  return *n;
}

// What every accessor relies on: an item size that fits the dtype and exactly the bytes of the
// shape. parseNpy only returns such arrays; a hand-made one that is not is refused, not overread.
void NpyArray::checkData() const {
  std::size_t natural = 0;
  switch (dtype) {
    case DType::Bool: case DType::Int8: case DType::UInt8: natural = 1; break;
    case DType::Int16: case DType::UInt16: case DType::Float16: natural = 2; break;
    case DType::Int32: case DType::UInt32: case DType::Float32: natural = 4; break;
    case DType::Int64: case DType::UInt64: case DType::Float64: natural = 8; break;
    case DType::Unicode: natural = itemsize != 0 && itemsize % 4 == 0 ? itemsize : 0; break;
  }
  if (natural == 0 || itemsize != natural)
    throw std::invalid_argument("array has item size " + std::to_string(itemsize) + ", which dtype " + dtypeString() + " cannot have");
  const std::size_t n = size();
  if (n > data.size() / itemsize || data.size() != n * itemsize)
    throw std::invalid_argument("array holds " + std::to_string(data.size()) + " bytes, shape " + shapeString() + " of " +
                                dtypeString() + " needs " + std::to_string(n) + " items of " + std::to_string(itemsize));
}

std::string NpyArray::shapeString() const {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i) s += ", ";
    s += std::to_string(shape[i]);
  }
  if (shape.size() == 1) s += ",";
  return s + ")";
}

void NpyArray::requireDType(DType type, std::size_t size) const {
  if (type != dtype || size != itemsize)
    throw std::invalid_argument("array has dtype " + dtypeString() + ", not " + dtypeName(type, size));
}

void NpyArray::checkCount(std::size_t count) const {
  if (count != size()) throw std::invalid_argument("value count " + std::to_string(count) + " does not match shape " + shapeString());
}

std::vector<double> NpyArray::asDoubles() const {
  if (dtype == DType::Unicode) throw std::invalid_argument("array of strings has no numeric values");
  checkData();
  const std::size_t n = size();
  std::vector<double> out(n);
  auto load = [&](auto tag) {
    using T = decltype(tag);
    for (std::size_t i = 0; i < n; ++i) {
      T v;
      std::memcpy(&v, data.data() + i * sizeof(T), sizeof(T));
      out[i] = static_cast<double>(v);
    }
  };
  switch (dtype) {
    case DType::Bool: load(std::uint8_t{}); break;
    case DType::Int8: load(std::int8_t{}); break;
    case DType::Int16: load(std::int16_t{}); break;
    case DType::Int32: load(std::int32_t{}); break;
    case DType::Int64: load(std::int64_t{}); break;
    case DType::UInt8: load(std::uint8_t{}); break;
    case DType::UInt16: load(std::uint16_t{}); break;
    case DType::UInt32: load(std::uint32_t{}); break;
    case DType::UInt64: load(std::uint64_t{}); break;
    case DType::Float16:
      for (std::size_t i = 0; i < n; ++i) {
        std::uint16_t h;
        std::memcpy(&h, data.data() + i * 2, 2);
        out[i] = halfToFloat(h);
      }
      break;
    case DType::Float32: load(float{}); break;
    case DType::Float64: load(double{}); break;
    case DType::Unicode: throw std::invalid_argument("array of strings has no numeric values");
  }
  return out;
}

std::vector<std::string> NpyArray::strings() const {
  if (dtype != DType::Unicode) throw std::invalid_argument("array has dtype " + dtypeString() + ", not a string dtype");
  checkData();
  const std::size_t n = size(), chars = itemsize / 4;
  std::vector<std::string> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < chars; ++k) {
      char32_t c;
      std::memcpy(&c, data.data() + (i * chars + k) * 4, 4);
      if (c == 0) break;
      appendUtf8(out[i], c);
    }
  }
  return out;
}

NpyArray NpyArray::fromStrings(std::vector<std::size_t> shape, const std::vector<std::string>& utf8) {
  NpyArray a;
  a.dtype = DType::Unicode;
  a.shape = std::move(shape);
  a.checkCount(utf8.size());
  std::vector<std::u32string> wide;
  std::size_t width = 1;  // numpy never makes '<U0' from non-empty lists
  for (const auto& s : utf8) {
    wide.push_back(decodeUtf8(s));
    width = std::max(width, wide.back().size());
  }
  a.itemsize = width * 4;
  a.data.assign(utf8.size() * a.itemsize, std::byte{0});
  for (std::size_t i = 0; i < wide.size(); ++i)
    std::memcpy(a.data.data() + i * a.itemsize, wide[i].data(), wide[i].size() * 4);
  return a;
}

NpyHeader parseNpyHeader(std::span<const std::byte> bytes, const std::string& source) {
  if (bytes.size() < 10 || std::memcmp(bytes.data(), kMagic, kMagicLen) != 0)
    fail(source, bytes.size() < 10 ? "file is too short to be an npy array (truncated?)" : "not an npy file (bad magic bytes)");
  const auto major = static_cast<unsigned>(bytes[6]);
  std::size_t hlen = 0, prefix = 0;
  if (major == 1) {
    hlen = static_cast<std::size_t>(bytes[8]) | (static_cast<std::size_t>(bytes[9]) << 8);
    prefix = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) fail(source, "npy header is truncated");
    for (int i = 0; i < 4; ++i) hlen |= static_cast<std::size_t>(bytes[8 + i]) << (8 * i);
    prefix = 12;
  } else {
    fail(source, "npy format version " + std::to_string(major) + " is not supported");
  }
  if (bytes.size() < prefix + hlen) fail(source, "npy header is truncated");
  const std::string_view text(reinterpret_cast<const char*>(bytes.data() + prefix), hlen);
  NpyHeader h = parseHeaderText(text, source);
  h.dataOffset = prefix + hlen;
  return h;
}

NpyArray parseNpy(std::span<const std::byte> bytes, const std::string& source) {
  const NpyHeader h = parseNpyHeader(bytes, source);
  const std::size_t need = dataBytes(h, source);
  const std::size_t have = bytes.size() - h.dataOffset;
  if (have < need)
    fail(source, "npy data is truncated: shape " + NpyArray{h.dtype, h.itemsize, h.shape, {}}.shapeString() + " of " +
                     dtypeName(h.dtype, h.itemsize) + " needs " + std::to_string(need) + " bytes, file holds " + std::to_string(have));
  NpyArray a{h.dtype, h.itemsize, h.shape, {}};
  auto payload = bytes.subspan(h.dataOffset, need);
  if (h.fortranOrder && h.shape.size() > 1) a.data = fortranToC(payload, h.shape, h.itemsize);
  else a.data.assign(payload.begin(), payload.end());
  return a;
}

std::vector<std::byte> serializeNpy(const NpyArray& a) {
  std::string order = (a.itemsize == 1 && a.dtype != DType::Unicode) ? "|" : "<";
  std::string dict = "{'descr': '" + order + a.dtypeString() + "', 'fortran_order': False, 'shape': " + a.shapeString() + ", }";
  if (!a.shape.empty()) {
    const auto digits = std::to_string(a.shape[0]).size();
    if (digits < kGrowthDigits) dict.append(kGrowthDigits - digits, ' ');
  }
  std::size_t hlen = dict.size() + 1;
  std::size_t prefix = 10;
  std::size_t pad = kAlign - ((prefix + hlen) % kAlign);
  if (hlen + pad > 0xFFFF) {
    prefix = 12;
    pad = kAlign - ((prefix + hlen) % kAlign);
  }
  dict.append(pad, ' ');
  dict += '\n';
  std::vector<std::byte> out;
  out.reserve(prefix + dict.size() + a.data.size());
  for (std::size_t i = 0; i < kMagicLen; ++i) out.push_back(static_cast<std::byte>(kMagic[i]));
  out.push_back(std::byte{static_cast<unsigned char>(prefix == 10 ? 1 : 2)});
  out.push_back(std::byte{0});
  const std::size_t len = dict.size();
  for (std::size_t i = 0; i < prefix - 8; ++i) out.push_back(static_cast<std::byte>((len >> (8 * i)) & 0xFF));
  for (char c : dict) out.push_back(static_cast<std::byte>(c));
  out.insert(out.end(), a.data.begin(), a.data.end());
  return out;
}

std::vector<std::byte> readFileBytes(const std::filesystem::path& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) throw FormatError(path, "file is missing");
  // A folder or a device opens as a stream too, and its "size" (-1, or endless) is no file's.
  if (!std::filesystem::is_regular_file(status)) throw FormatError(path, "is not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(path, "cannot be opened");
  in.seekg(0, std::ios::end);
  const std::streamoff end = in.tellg();
  if (end < 0) throw FormatError(path, "cannot be read");
  const auto size = static_cast<std::size_t>(end);
  in.seekg(0);
  std::vector<std::byte> bytes(size);
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size)))
    throw FormatError(path, "read failed");
  return bytes;
}

NpyArray readNpy(const std::filesystem::path& path) { return parseNpy(readFileBytes(path), path.string()); }

NpyHeader readNpyHeader(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(path, std::filesystem::exists(path) ? "cannot be opened" : "file is missing");
  std::vector<std::byte> head(4096);
  in.read(reinterpret_cast<char*>(head.data()), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  const NpyHeader h = parseNpyHeader(head, path.string());
  const auto fileSize = std::filesystem::file_size(path);
  const std::size_t need = dataBytes(h, path.string());
  if (fileSize < h.dataOffset || fileSize - h.dataOffset < need)
    throw FormatError(path, "npy data is truncated: needs " + std::to_string(need) + " bytes, file holds " +
                                std::to_string(fileSize - h.dataOffset));
  return h;
}

void writeNpy(const std::filesystem::path& path, const NpyArray& array) {
  writeFileAtomic(path, serializeNpy(array));
}

}  // namespace hocap::io
