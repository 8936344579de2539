#include "detect/tflite_model.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace hocap::detect {
namespace {

// IEEE half to float: the hand models store their weights as float16 behind DEQUANTIZE.
float halfToFloat(std::uint16_t h) {
  const int sign = (h >> 15) & 1, exponent = (h >> 10) & 0x1f, mantissa = h & 0x3ff;
  float v;
  if (exponent == 0) v = std::ldexp(static_cast<float>(mantissa), -24);
  else if (exponent == 31) v = mantissa ? NAN : INFINITY;
  else v = std::ldexp(static_cast<float>(mantissa | 0x400), exponent - 25);
  return sign ? -v : v;
}

}  // namespace

std::uint32_t FlatTable::u32(std::size_t at) const {
  if (at + 4 > bytes_->size()) throw std::runtime_error("tflite: offset past the end of the model");
  std::uint32_t v;
  std::memcpy(&v, bytes_->data() + at, 4);
  return v;
}

std::size_t FlatTable::deref(std::size_t at) const { return at + u32(at); }

std::size_t FlatTable::fieldPos(int field) const {
  if (!bytes_) return 0;
  std::int32_t soffset;
  std::memcpy(&soffset, bytes_->data() + pos_, 4);
  const std::size_t vtable = static_cast<std::size_t>(static_cast<std::int64_t>(pos_) - soffset);
  std::uint16_t vsize;
  std::memcpy(&vsize, bytes_->data() + vtable, 2);
  const std::size_t slot = 4 + 2 * static_cast<std::size_t>(field);
  if (slot + 2 > vsize) return 0;  // field newer than the writer
  std::uint16_t rel;
  std::memcpy(&rel, bytes_->data() + vtable + slot, 2);
  return rel ? pos_ + rel : 0;
}

std::int64_t FlatTable::integer(int field, int byteWidth, std::int64_t fallback) const {
  const std::size_t at = fieldPos(field);
  if (!at) return fallback;
  switch (byteWidth) {
    case 1: return static_cast<std::int8_t>((*bytes_)[at]);
    case 2: { std::int16_t v; std::memcpy(&v, bytes_->data() + at, 2); return v; }
    case 4: { std::int32_t v; std::memcpy(&v, bytes_->data() + at, 4); return v; }
    default: { std::int64_t v; std::memcpy(&v, bytes_->data() + at, 8); return v; }
  }
}

float FlatTable::real(int field, float fallback) const {
  const std::size_t at = fieldPos(field);
  if (!at) return fallback;
  float v;
  std::memcpy(&v, bytes_->data() + at, 4);
  return v;
}

FlatTable FlatTable::table(int field) const {
  const std::size_t at = fieldPos(field);
  return at ? FlatTable(bytes_, deref(at)) : FlatTable();
}

std::vector<FlatTable> FlatTable::tables(int field) const {
  std::vector<FlatTable> out;
  const std::size_t at = fieldPos(field);
  if (!at) return out;
  const std::size_t vec = deref(at);
  const std::uint32_t n = u32(vec);
  for (std::uint32_t i = 0; i < n; ++i) out.emplace_back(bytes_, deref(vec + 4 + 4 * i));
  return out;
}

std::vector<std::int32_t> FlatTable::ints(int field) const {
  std::vector<std::int32_t> out;
  const std::size_t at = fieldPos(field);
  if (!at) return out;
  const std::size_t vec = deref(at);
  const std::uint32_t n = u32(vec);
  for (std::uint32_t i = 0; i < n; ++i) out.push_back(static_cast<std::int32_t>(u32(vec + 4 + 4 * i)));
  return out;
}

std::string FlatTable::string(int field) const {
  const auto [at, n] = byteVector(field);
  return n ? std::string(reinterpret_cast<const char*>(bytes_->data() + at), n) : std::string();
}

std::pair<std::size_t, std::size_t> FlatTable::byteVector(int field) const {
  const std::size_t at = fieldPos(field);
  if (!at) return {0, 0};
  const std::size_t vec = deref(at);
  const std::uint32_t n = u32(vec);
  if (vec + 4 + n > bytes_->size()) throw std::runtime_error("tflite: vector past the end of the model");
  return {vec + 4, n};
}

TfliteModel TfliteModel::load(const std::filesystem::path& file, std::size_t offset, std::size_t size) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open model file " + file.string());
  in.seekg(0, std::ios::end);
  const auto total = static_cast<std::size_t>(in.tellg());
  if (size == 0) size = total > offset ? total - offset : 0;
  if (offset + size > total || size < 16) throw std::runtime_error(file.string() + ": too short for a TFLite model at the given offset");
  TfliteModel m;
  m.bytes_.resize(size);
  in.seekg(static_cast<std::streamoff>(offset));
  in.read(reinterpret_cast<char*>(m.bytes_.data()), static_cast<std::streamsize>(size));
  // The file identifier "TFL3" sits right after the root offset.
  if (std::memcmp(m.bytes_.data() + 4, "TFL3", 4) != 0) throw std::runtime_error(file.string() + ": not a TFLite model (no TFL3 identifier)");

  std::uint32_t root;
  std::memcpy(&root, m.bytes_.data(), 4);
  const FlatTable model(&m.bytes_, root);
  // Model: 1 operator_codes, 2 subgraphs, 4 buffers.
  std::vector<int> codes;
  for (const auto& oc : model.tables(1)) {
    // OperatorCode: 0 deprecated_builtin_code (int8), 3 builtin_code (int32); the larger wins
    // because old writers leave builtin_code at 0 and new ones cap the deprecated one at 127.
    const auto deprecated = oc.integer(0, 1, 0), code = oc.integer(3, 4, 0);
    codes.push_back(static_cast<int>(std::max(deprecated, code)));
  }
  for (const auto& b : model.tables(4)) m.buffers_.push_back(b.byteVector(0));
  const auto subgraphs = model.tables(2);
  if (subgraphs.empty()) throw std::runtime_error(file.string() + ": TFLite model without a subgraph");
  const FlatTable& g = subgraphs.front();
  // SubGraph: 0 tensors, 1 inputs, 2 outputs, 3 operators.
  for (const auto& t : g.tables(0)) {
    // Tensor: 0 shape, 1 type, 2 buffer, 3 name.
    TfliteTensor tensor;
    for (int d : t.ints(0)) tensor.shape.push_back(d);
    tensor.type = static_cast<TensorType>(t.integer(1, 1, 0));
    tensor.buffer = static_cast<std::uint32_t>(t.integer(2, 4, 0));
    tensor.name = t.string(3);
    m.tensors.push_back(std::move(tensor));
  }
  m.inputs = g.ints(1);
  m.outputs = g.ints(2);
  for (const auto& o : g.tables(3)) {
    // Operator: 0 opcode_index, 1 inputs, 2 outputs, 3 builtin_options_type, 4 builtin_options.
    TfliteOperator op;
    const auto index = static_cast<std::size_t>(o.integer(0, 4, 0));
    if (index >= codes.size()) throw std::runtime_error(file.string() + ": operator code index out of range");
    op.builtin = codes[index];
    op.inputs = o.ints(1);
    op.outputs = o.ints(2);
    op.options = o.table(4);
    m.operators.push_back(std::move(op));
  }
  return m;
}

bool TfliteModel::isConstant(int tensor) const {
  const auto b = tensors.at(static_cast<std::size_t>(tensor)).buffer;
  return b != 0 && b < buffers_.size() && buffers_[b].second > 0;
}

std::vector<float> TfliteModel::constantFloats(int tensor) const {
  std::vector<float> out;
  if (!isConstant(tensor)) return out;
  const auto& t = tensors[static_cast<std::size_t>(tensor)];
  const auto [at, n] = buffers_[t.buffer];
  const std::uint8_t* p = bytes_.data() + at;
  if (t.type == TensorType::Float16) {
    out.resize(n / 2);
    for (std::size_t i = 0; i < out.size(); ++i) {
      std::uint16_t h;
      std::memcpy(&h, p + 2 * i, 2);
      out[i] = halfToFloat(h);
    }
  } else if (t.type == TensorType::Float32) {
    out.resize(n / 4);
    std::memcpy(out.data(), p, out.size() * 4);
  } else {
    for (auto v : constantInts(tensor)) out.push_back(static_cast<float>(v));
  }
  return out;
}

std::vector<std::int32_t> TfliteModel::constantInts(int tensor) const {
  std::vector<std::int32_t> out;
  if (!isConstant(tensor)) return out;
  const auto& t = tensors[static_cast<std::size_t>(tensor)];
  const auto [at, n] = buffers_[t.buffer];
  const std::uint8_t* p = bytes_.data() + at;
  if (t.type == TensorType::Int32) {
    out.resize(n / 4);
    std::memcpy(out.data(), p, out.size() * 4);
  } else if (t.type == TensorType::Int64) {
    for (std::size_t i = 0; i + 8 <= n; i += 8) {
      std::int64_t v;
      std::memcpy(&v, p + i, 8);
      out.push_back(static_cast<std::int32_t>(v));
    }
  }
  return out;
}

}  // namespace hocap::detect
