#include "detect/tflite_model.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "io/format_error.h"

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

FlatTable::FlatTable(std::shared_ptr<const FlatBuffer> buffer, std::size_t pos) : buffer_(std::move(buffer)), pos_(pos) {
  need(pos_, 4, "table");
}

void FlatTable::fail(const std::string& what) const { throw io::FormatError(buffer_->file, "TFLite model: " + what); }

// Sizes are at most kMaxBytes, so `at + n` cannot wrap; the check is written without it anyway.
void FlatTable::need(std::size_t at, std::size_t n, const char* what) const {
  const std::size_t size = buffer_->bytes.size();
  if (at > size || n > size - at)
    fail(std::string(what) + " at byte " + std::to_string(at) + " (" + std::to_string(n) + " bytes) runs past the end of the " +
         std::to_string(size) + " bytes");
}

std::uint32_t FlatTable::u32(std::size_t at) const {
  need(at, 4, "offset");
  std::uint32_t v;
  std::memcpy(&v, buffer_->bytes.data() + at, 4);
  return v;
}

std::size_t FlatTable::deref(std::size_t at) const {
  const std::size_t target = at + u32(at);  // at < 2^29, the offset < 2^32: no wrap in size_t
  need(target, 4, "offset target");
  return target;
}

// The vtable: [u16 vtable size][u16 table size][u16 offset per field]; the table starts with
// a signed offset back (or forward) to it.
std::size_t FlatTable::fieldPos(int field, std::size_t width) const {
  if (!buffer_ || field < 0) return 0;
  const auto& b = buffer_->bytes;
  std::int32_t soffset;
  std::memcpy(&soffset, b.data() + pos_, 4);  // inside: checked when the table was made
  const std::int64_t vtable = static_cast<std::int64_t>(pos_) - soffset;
  if (vtable < 0) fail("vtable of the table at byte " + std::to_string(pos_) + " lies before the start");
  const auto vt = static_cast<std::size_t>(vtable);
  need(vt, 4, "vtable");
  std::uint16_t vsize;
  std::memcpy(&vsize, b.data() + vt, 2);
  if (vsize < 4 || vsize % 2) fail("vtable at byte " + std::to_string(vt) + " has an invalid size " + std::to_string(vsize));
  need(vt, vsize, "vtable");
  const std::size_t slot = 4 + 2 * static_cast<std::size_t>(field);
  if (slot + 2 > vsize) return 0;  // field newer than the writer
  std::uint16_t rel;
  std::memcpy(&rel, b.data() + vt + slot, 2);
  if (!rel) return 0;
  if (rel < 4) fail("field " + std::to_string(field) + " of the table at byte " + std::to_string(pos_) + " overlaps its header");
  need(pos_ + rel, width, "field");
  return pos_ + rel;
}

std::int64_t FlatTable::integer(int field, int byteWidth, std::int64_t fallback) const {
  const std::size_t width = byteWidth == 1 || byteWidth == 2 || byteWidth == 4 ? static_cast<std::size_t>(byteWidth) : 8;
  const std::size_t at = fieldPos(field, width);
  if (!at) return fallback;
  const std::uint8_t* p = buffer_->bytes.data() + at;
  switch (width) {
    case 1: return static_cast<std::int8_t>(*p);
    case 2: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
    case 4: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
    default: { std::int64_t v; std::memcpy(&v, p, 8); return v; }
  }
}

float FlatTable::real(int field, float fallback) const {
  const std::size_t at = fieldPos(field, 4);
  if (!at) return fallback;
  float v;
  std::memcpy(&v, buffer_->bytes.data() + at, 4);
  return v;
}

FlatTable FlatTable::table(int field) const {
  const std::size_t at = fieldPos(field, 4);
  return at ? FlatTable(buffer_, deref(at)) : FlatTable();
}

std::pair<std::size_t, std::size_t> FlatTable::vector(int field, std::size_t elementSize) const {
  const std::size_t at = fieldPos(field, 4);
  if (!at) return {0, 0};
  const std::size_t vec = deref(at);
  const std::uint32_t n = u32(vec);
  // A length is believed only as far as the bytes after it can hold it (a length of 2^31
  // must not become an allocation or a loop of 2^31).
  const std::size_t room = (buffer_->bytes.size() - vec - 4) / elementSize;
  if (n > room)
    fail("vector at byte " + std::to_string(vec) + " claims " + std::to_string(n) + " elements, the model has room for " + std::to_string(room));
  return {vec + 4, n};
}

std::size_t FlatTable::vectorSize(int field) const { return vector(field, 1).second; }

std::vector<FlatTable> FlatTable::tables(int field) const {
  std::vector<FlatTable> out;
  const auto [first, n] = vector(field, 4);
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) out.emplace_back(buffer_, deref(first + 4 * i));
  return out;
}

std::vector<std::int32_t> FlatTable::ints(int field) const {
  const auto [first, n] = vector(field, 4);
  std::vector<std::int32_t> out(n);
  if (n) std::memcpy(out.data(), buffer_->bytes.data() + first, 4 * n);
  return out;
}

std::string FlatTable::string(int field) const {
  const auto [at, n] = byteVector(field);
  return n ? std::string(reinterpret_cast<const char*>(buffer_->bytes.data() + at), n) : std::string();
}

std::pair<std::size_t, std::size_t> FlatTable::byteVector(int field) const { return vector(field, 1); }

namespace {

// Tables may share their vectors: a thousand tensors naming one long shape or name would
// make a small file expand without end. What the reader copies out is bounded by the bytes.
class CopyBudget {
 public:
  CopyBudget(std::size_t bytes, std::filesystem::path file) : left_(8 * bytes + 4096), file_(std::move(file)) {}
  void take(std::size_t n) {
    if (n > left_) throw io::FormatError(file_, "TFLite model: its tables copy out more than its bytes can hold (shared vectors?)");
    left_ -= n;
  }

 private:
  std::size_t left_;
  std::filesystem::path file_;
};

std::vector<std::uint8_t> readModelBytes(const std::filesystem::path& file, std::size_t offset, std::size_t size) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw io::FormatError(file, std::filesystem::exists(file) ? "cannot open the model file" : "model file is missing");
  in.seekg(0, std::ios::end);
  const std::streamoff end = in.tellg();
  if (end < 0) throw io::FormatError(file, "cannot read the model file");
  const auto total = static_cast<std::size_t>(end);
  if (offset > total) throw io::FormatError(file, "model offset " + std::to_string(offset) + " is past the end of the file");
  if (size == 0) size = total - offset;
  if (size > total - offset || size < 16) throw io::FormatError(file, "too short for a TFLite model at the given offset");
  if (size > TfliteModel::kMaxBytes)
    throw io::FormatError(file, "TFLite model of " + std::to_string(size) + " bytes is larger than the " +
                                    std::to_string(TfliteModel::kMaxBytes >> 20) + " MiB a model may have");
  std::vector<std::uint8_t> bytes(size);
  in.seekg(static_cast<std::streamoff>(offset));
  if (!in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size))) throw io::FormatError(file, "model file read failed");
  return bytes;
}

void checkTensorIndices(const std::vector<int>& list, std::size_t tensors, bool optional, const std::filesystem::path& file,
                        const std::string& where) {
  for (int t : list)
    if (t >= static_cast<int>(tensors) || t < (optional ? -1 : 0))
      throw io::FormatError(file, "TFLite model: " + where + " names tensor " + std::to_string(t) + " of " + std::to_string(tensors));
}

}  // namespace

TfliteModel TfliteModel::load(const std::filesystem::path& file, std::size_t offset, std::size_t size) {
  TfliteModel m;
  m.buffer_->file = file;
  m.buffer_->bytes = readModelBytes(file, offset, size);
  const auto& bytes = m.buffer_->bytes;
  // The file identifier "TFL3" sits right after the root offset.
  if (std::memcmp(bytes.data() + 4, "TFL3", 4) != 0) throw io::FormatError(file, "not a TFLite model (no TFL3 identifier)");
  CopyBudget budget(bytes.size(), file);

  std::uint32_t root;
  std::memcpy(&root, bytes.data(), 4);
  const FlatTable model(m.buffer_, root);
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
  if (subgraphs.empty()) throw io::FormatError(file, "TFLite model without a subgraph");
  const FlatTable& g = subgraphs.front();
  // SubGraph: 0 tensors, 1 inputs, 2 outputs, 3 operators.
  const auto tensors = g.tables(0);
  budget.take(tensors.size() * sizeof(TfliteTensor));
  for (const auto& t : tensors) {
    // Tensor: 0 shape, 1 type, 2 buffer, 3 name.
    TfliteTensor tensor;
    if (t.vectorSize(0) > kMaxRank)
      throw io::FormatError(file, "TFLite model: tensor " + std::to_string(m.tensors.size()) + " has " + std::to_string(t.vectorSize(0)) +
                                      " dimensions (at most " + std::to_string(kMaxRank) + ")");
    for (int d : t.ints(0)) tensor.shape.push_back(d);
    tensor.type = static_cast<TensorType>(t.integer(1, 1, 0));
    tensor.buffer = static_cast<std::uint32_t>(t.integer(2, 4, 0));
    budget.take(t.byteVector(3).second);
    tensor.name = t.string(3);
    m.tensors.push_back(std::move(tensor));
  }
  // Tensors may share a buffer, but each unpacks its own copy: the sum stays near the bytes.
  std::size_t constants = 0;
  for (std::size_t t = 0; t < m.tensors.size(); ++t) constants += m.constantBytes(static_cast<int>(t));
  if (constants > 2 * bytes.size())
    throw io::FormatError(file, "TFLite model: its tensors name " + std::to_string(constants) + " bytes of constants, more than twice its size");
  m.inputs = g.ints(1);
  m.outputs = g.ints(2);
  checkTensorIndices(m.inputs, m.tensors.size(), false, file, "the subgraph's inputs");
  checkTensorIndices(m.outputs, m.tensors.size(), false, file, "the subgraph's outputs");
  for (const auto& o : g.tables(3)) {
    // Operator: 0 opcode_index, 1 inputs, 2 outputs, 3 builtin_options_type, 4 builtin_options.
    TfliteOperator op;
    const std::string where = "operator #" + std::to_string(m.operators.size());
    const auto index = o.integer(0, 4, 0);
    if (index < 0 || index >= static_cast<std::int64_t>(codes.size())) throw io::FormatError(file, "TFLite model: " + where + ": operator code index out of range");
    op.builtin = codes[static_cast<std::size_t>(index)];
    budget.take(4 * (o.vectorSize(1) + o.vectorSize(2)) + sizeof(TfliteOperator));
    op.inputs = o.ints(1);
    op.outputs = o.ints(2);
    checkTensorIndices(op.inputs, m.tensors.size(), true, file, where + "'s inputs");
    checkTensorIndices(op.outputs, m.tensors.size(), false, file, where + "'s outputs");
    op.options = o.table(4);
    m.operators.push_back(std::move(op));
  }
  return m;
}

const TfliteTensor& TfliteModel::tensorAt(int tensor) const {
  if (tensor < 0 || tensor >= static_cast<int>(tensors.size()))
    throw io::FormatError(file(), "TFLite model: no tensor " + std::to_string(tensor) + " (of " + std::to_string(tensors.size()) + ")");
  return tensors[static_cast<std::size_t>(tensor)];
}

bool TfliteModel::isConstant(int tensor) const {
  const auto b = tensorAt(tensor).buffer;
  return b != 0 && b < buffers_.size() && buffers_[b].second > 0;
}

std::size_t TfliteModel::constantBytes(int tensor) const {
  return isConstant(tensor) ? buffers_[tensors[static_cast<std::size_t>(tensor)].buffer].second : 0;
}

std::vector<float> TfliteModel::constantFloats(int tensor) const {
  std::vector<float> out;
  if (!isConstant(tensor)) return out;
  const auto& t = tensors[static_cast<std::size_t>(tensor)];
  const auto [at, n] = buffers_[t.buffer];
  const std::uint8_t* p = buffer_->bytes.data() + at;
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
  const std::uint8_t* p = buffer_->bytes.data() + at;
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
