#include "io/pickle_writer.h"

#include <bit>
#include <cstring>
#include <stdexcept>

namespace hocap::io {
namespace {

// Opcodes of pickle protocol 2 (Python's pickletools names).
constexpr unsigned char kProto = 0x80, kStop = '.', kNone = 'N', kTrue = 0x88, kFalse = 0x89;
constexpr unsigned char kBinInt = 'J', kBinInt1 = 'K', kBinInt2 = 'M', kLong1 = 0x8a, kBinFloat = 'G';
constexpr unsigned char kShortBinString = 'U', kBinString = 'T', kGlobal = 'c', kMark = '(';
constexpr unsigned char kTuple = 't', kEmptyTuple = ')', kTuple1 = 0x85, kTuple2 = 0x86, kTuple3 = 0x87;
constexpr unsigned char kEmptyDict = '}', kSetItems = 'u', kReduce = 'R', kBuild = 'b';

}  // namespace

PickleWriter::PickleWriter() {
  op(kProto);
  op(2);
}

void PickleWriter::op(unsigned char code) { out_.push_back(static_cast<std::byte>(code)); }

void PickleWriter::raw(const void* p, std::size_t n) {
  const auto* b = static_cast<const std::byte*>(p);
  out_.insert(out_.end(), b, b + n);
}

void PickleWriter::none() { op(kNone); }
void PickleWriter::boolean(bool v) { op(v ? kTrue : kFalse); }

void PickleWriter::integer(std::int64_t v) {
  if (v >= 0 && v < 256) {
    op(kBinInt1);
    op(static_cast<unsigned char>(v));
  } else if (v >= 0 && v < 65536) {
    op(kBinInt2);
    op(static_cast<unsigned char>(v & 0xFF));
    op(static_cast<unsigned char>(v >> 8));
  } else if (v >= INT32_MIN && v <= INT32_MAX) {
    op(kBinInt);
    const auto u = static_cast<std::uint32_t>(static_cast<std::int32_t>(v));
    for (int i = 0; i < 4; ++i) op(static_cast<unsigned char>((u >> (8 * i)) & 0xFF));
  } else {
    // LONG1: little-endian two's complement, 8 bytes suffice for int64.
    op(kLong1);
    op(8);
    const auto u = static_cast<std::uint64_t>(v);
    for (int i = 0; i < 8; ++i) op(static_cast<unsigned char>((u >> (8 * i)) & 0xFF));
  }
}

void PickleWriter::real(double v) {
  op(kBinFloat);
  const auto u = std::bit_cast<std::uint64_t>(v);
  for (int i = 7; i >= 0; --i) op(static_cast<unsigned char>((u >> (8 * i)) & 0xFF));  // big-endian
}

void PickleWriter::str(std::string_view bytes) {
  if (bytes.size() < 256) {
    op(kShortBinString);
    op(static_cast<unsigned char>(bytes.size()));
  } else {
    if (bytes.size() > INT32_MAX) throw std::length_error("pickle: string too long");
    op(kBinString);
    const auto n = static_cast<std::uint32_t>(bytes.size());
    for (int i = 0; i < 4; ++i) op(static_cast<unsigned char>((n >> (8 * i)) & 0xFF));
  }
  raw(bytes.data(), bytes.size());
}

void PickleWriter::global(std::string_view module, std::string_view name) {
  op(kGlobal);
  raw(module.data(), module.size());
  op('\n');
  raw(name.data(), name.size());
  op('\n');
}

void PickleWriter::mark() { op(kMark); }
void PickleWriter::tupleFromMark() { op(kTuple); }

void PickleWriter::tuple(int n) {
  static constexpr unsigned char codes[] = {kEmptyTuple, kTuple1, kTuple2, kTuple3};
  if (n < 0 || n > 3) throw std::invalid_argument("pickle: tuple(n) takes 0 to 3 items");
  op(codes[n]);
}

void PickleWriter::emptyDict() { op(kEmptyDict); }
void PickleWriter::setItemsFromMark() { op(kSetItems); }
void PickleWriter::reduce() { op(kReduce); }
void PickleWriter::build() { op(kBuild); }

void PickleWriter::dtype(const NpyArray& a) {
  // numpy.dtype('f8', False, True) with state (3, '<', None, None, None, -1, -1, 0).
  global("numpy", "dtype");
  str(a.dtypeString());
  boolean(false);
  boolean(true);
  tuple(3);
  reduce();
  mark();
  integer(3);
  str(a.itemsize == 1 ? "|" : "<");
  none();
  none();
  none();
  integer(-1);
  integer(-1);
  integer(0);
  tupleFromMark();
  build();
}

void PickleWriter::ndarray(const NpyArray& a) {
  if (a.dtype == DType::Unicode) throw std::invalid_argument("pickle: string arrays are not written");
  global("numpy.core.multiarray", "_reconstruct");
  global("numpy", "ndarray");
  integer(0);
  tuple(1);
  str("b");
  tuple(3);
  reduce();
  // state: (version 1, shape, dtype, is_fortran False, raw C-order bytes)
  mark();
  integer(1);
  mark();
  for (auto d : a.shape) integer(static_cast<std::int64_t>(d));
  tupleFromMark();
  dtype(a);
  boolean(false);
  str(std::string_view(reinterpret_cast<const char*>(a.data.data()), a.data.size()));
  tupleFromMark();
  build();
}

void PickleWriter::cscMatrix(std::size_t rows, std::size_t cols, const NpyArray& data, const NpyArray& indices,
                             const NpyArray& indptr) {
  global("copy_reg", "_reconstructor");
  global("scipy.sparse.csc", "csc_matrix");
  global("__builtin__", "object");
  none();
  tuple(3);
  reduce();
  emptyDict();
  mark();
  str("_shape");
  integer(static_cast<std::int64_t>(rows));
  integer(static_cast<std::int64_t>(cols));
  tuple(2);
  str("data");
  ndarray(data);
  str("indices");
  ndarray(indices);
  str("indptr");
  ndarray(indptr);
  str("maxprint");
  integer(50);
  setItemsFromMark();
  build();
}

std::vector<std::byte> PickleWriter::finish() {
  op(kStop);
  return std::move(out_);
}

}  // namespace hocap::io
