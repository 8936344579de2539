#pragma once
// NumPy's .npy format (format versions 1.0 and 2.0), read and written byte for byte as
// numpy.save writes it, so that a file Studio rewrites is identical to numpy's own.
// Arrays are kept as raw little-endian bytes in C order plus a dtype and a shape; typed
// access checks the dtype so that a float64 file is never read as float32 by accident.
#include <complex>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace hocap::io {

enum class DType { Bool, Int8, Int16, Int32, Int64, UInt8, UInt16, UInt32, UInt64, Float16, Float32, Float64, Unicode };

// numpy's dtype string of a type, without byte order ("f4", "i8", "U13").
std::string dtypeName(DType type, std::size_t itemsize);

template <typename T> constexpr DType dtypeOf();
template <> constexpr DType dtypeOf<bool>() { return DType::Bool; }
template <> constexpr DType dtypeOf<std::int8_t>() { return DType::Int8; }
template <> constexpr DType dtypeOf<std::int16_t>() { return DType::Int16; }
template <> constexpr DType dtypeOf<std::int32_t>() { return DType::Int32; }
template <> constexpr DType dtypeOf<std::int64_t>() { return DType::Int64; }
template <> constexpr DType dtypeOf<std::uint8_t>() { return DType::UInt8; }
template <> constexpr DType dtypeOf<std::uint16_t>() { return DType::UInt16; }
template <> constexpr DType dtypeOf<std::uint32_t>() { return DType::UInt32; }
template <> constexpr DType dtypeOf<std::uint64_t>() { return DType::UInt64; }
template <> constexpr DType dtypeOf<float>() { return DType::Float32; }
template <> constexpr DType dtypeOf<double>() { return DType::Float64; }

struct NpyArray {
  DType dtype = DType::Float32;
  std::size_t itemsize = 4;          // bytes per element (Unicode: 4 per character)
  std::vector<std::size_t> shape;    // empty = a 0-d scalar
  std::vector<std::byte> data;       // C order, little-endian

  std::size_t size() const;          // number of elements; std::length_error if that overflows
  std::string dtypeString() const { return dtypeName(dtype, itemsize); }
  std::string shapeString() const;   // "(2, 30, 7)" as numpy prints it

  template <typename T>
  std::vector<T> values() const {
    requireDType(dtypeOf<T>(), sizeof(T));
    checkData();
    std::vector<T> out(size());
    if (!out.empty()) std::memcpy(out.data(), data.data(), out.size() * sizeof(T));
    return out;
  }
  // Each accessor throws std::invalid_argument, never reads past `data`, when `data` does not
  // hold exactly size() items of `itemsize` (parseNpy never returns such an array).
  // Any integer or float dtype, converted; for readers that accept float32 or float64.
  std::vector<double> asDoubles() const;
  std::vector<std::string> strings() const;  // Unicode arrays, as UTF-8

  template <typename T>
  static NpyArray from(std::vector<std::size_t> shape, std::span<const T> values) {
    NpyArray a;
    a.dtype = dtypeOf<T>();
    a.itemsize = sizeof(T);
    a.shape = std::move(shape);
    a.checkCount(values.size());
    const auto bytes = std::as_bytes(values);
    a.data.assign(bytes.begin(), bytes.end());
    return a;
  }
  template <typename T>
  static NpyArray from(std::vector<std::size_t> shape, const std::vector<T>& values) {
    return from<T>(std::move(shape), std::span<const T>(values));
  }
  // A '<U' array; the width is the longest string, as numpy picks it.
  static NpyArray fromStrings(std::vector<std::size_t> shape, const std::vector<std::string>& utf8);

 private:
  void requireDType(DType type, std::size_t size) const;
  void checkData() const;
  void checkCount(std::size_t count) const;
};

// What the header says, without reading the data: for `hocap info` on large files.
struct NpyHeader {
  DType dtype = DType::Float32;
  std::size_t itemsize = 4;
  std::vector<std::size_t> shape;
  bool fortranOrder = false;
  std::size_t dataOffset = 0;  // bytes before the array data
};

// `source` names the file (or "archive.npz:key") in error messages.
NpyHeader parseNpyHeader(std::span<const std::byte> bytes, const std::string& source);
NpyArray parseNpy(std::span<const std::byte> bytes, const std::string& source);
std::vector<std::byte> serializeNpy(const NpyArray& array);

NpyArray readNpy(const std::filesystem::path& path);
// Reads only the header and checks the file is long enough to hold the data.
NpyHeader readNpyHeader(const std::filesystem::path& path);
void writeNpy(const std::filesystem::path& path, const NpyArray& array);

std::vector<std::byte> readFileBytes(const std::filesystem::path& path);

}  // namespace hocap::io
