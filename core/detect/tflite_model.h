#pragma once
// The parts of a TFLite flatbuffer (schema.fbs of TensorFlow Lite) that the MediaPipe hand
// models use: tensors, constant buffers and operators with their builtin options. OpenCV 4.6
// reads no TFLite, and the schema does not ship in Debian, so this reads the few tables by
// their field numbers instead of generated code.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace hocap::detect {

// The model's bytes, shared by every table read from them (a table stays valid however the
// model is copied or moved), and the file they came from, which every error names.
struct FlatBuffer {
  std::vector<std::uint8_t> bytes;
  std::filesystem::path file;
};

// A table inside the model's bytes; field(i) are the schema's field numbers (0-based). Every
// offset, vtable entry, vector length and string is checked against the bytes before it is
// read (a model is data from elsewhere): io::FormatError naming the model file otherwise.
class FlatTable {
 public:
  FlatTable() = default;
  // Checks that the table's header (its offset to the vtable) lies inside the bytes.
  FlatTable(std::shared_ptr<const FlatBuffer> buffer, std::size_t pos);
  bool valid() const { return buffer_ != nullptr; }
  bool has(int field) const { return fieldPos(field, 1) != 0; }
  std::int64_t integer(int field, int byteWidth, std::int64_t fallback) const;  // signed scalar
  float real(int field, float fallback) const;
  FlatTable table(int field) const;
  std::vector<FlatTable> tables(int field) const;
  std::vector<std::int32_t> ints(int field) const;
  std::string string(int field) const;
  // The bytes of a [ubyte] vector: offset and size within the model's bytes.
  std::pair<std::size_t, std::size_t> byteVector(int field) const;
  // Elements of the vector at `field` (0 when absent), without reading them.
  std::size_t vectorSize(int field) const;

 private:
  std::size_t fieldPos(int field, std::size_t width) const;  // 0 when absent
  std::size_t deref(std::size_t at) const;
  // The vector at `field`: position of its first element and its length, checked to fit.
  std::pair<std::size_t, std::size_t> vector(int field, std::size_t elementSize) const;
  std::uint32_t u32(std::size_t at) const;
  void need(std::size_t at, std::size_t n, const char* what) const;
  [[noreturn]] void fail(const std::string& what) const;
  std::shared_ptr<const FlatBuffer> buffer_;
  std::size_t pos_ = 0;
};

enum class TensorType { Float32 = 0, Float16 = 1, Int32 = 2, UInt8 = 3, Int64 = 4, Int8 = 9 };

struct TfliteTensor {
  std::vector<int> shape;
  TensorType type = TensorType::Float32;
  std::uint32_t buffer = 0;  // 0: no constant data
  std::string name;
};

struct TfliteOperator {
  int builtin = -1;  // BuiltinOperator enum value (CONV_2D = 3, ...)
  std::vector<int> inputs, outputs;  // tensor indices, -1 for an omitted optional input
  FlatTable options;  // the builtin options table, invalid when absent
};

// BuiltinOperator values of the schema used by the hand models.
namespace op {
inline constexpr int Add = 0, Concatenation = 2, Conv2d = 3, DepthwiseConv2d = 4, Dequantize = 6,
                     FullyConnected = 9, Logistic = 14, MaxPool2d = 17, Relu = 19, Relu6 = 21, Reshape = 22,
                     ResizeBilinear = 23, Pad = 34, Mean = 40, Prelu = 54;
}

class TfliteModel {
 public:
  // `offset`/`size` select a model inside a packed file (MediaPipe's packed assets);
  // size 0 reads to the end. Throws io::FormatError naming the file when it is not a model, is
  // cut short, or holds an offset, length, index or shape that its bytes cannot back.
  static TfliteModel load(const std::filesystem::path& file, std::size_t offset = 0, std::size_t size = 0);
  // A model larger than this is not read at all (the hand models are 2 to 6 MB).
  static constexpr std::size_t kMaxBytes = std::size_t{64} << 20;
  // Tensor shapes have at most this many dimensions (TFLite's kernels stop at 6 or so).
  static constexpr std::size_t kMaxRank = 8;

  const std::filesystem::path& file() const { return buffer_->file; }

  std::vector<TfliteTensor> tensors;
  std::vector<TfliteOperator> operators;
  std::vector<int> inputs, outputs;

  // The constant data of a tensor as float (float32 or float16 stored); empty when none.
  // `tensor` must be one of `tensors` (FormatError otherwise).
  std::vector<float> constantFloats(int tensor) const;
  std::vector<std::int32_t> constantInts(int tensor) const;
  bool isConstant(int tensor) const;
  // Bytes of a tensor's constant data (0 when none): what constantFloats() would unpack.
  std::size_t constantBytes(int tensor) const;
  // All the model's bytes: the net builder copies out no more than a few times this.
  std::size_t sizeInBytes() const { return buffer_->bytes.size(); }

 private:
  const TfliteTensor& tensorAt(int tensor) const;
  std::shared_ptr<FlatBuffer> buffer_ = std::make_shared<FlatBuffer>();
  std::vector<std::pair<std::size_t, std::size_t>> buffers_;  // offset, size in the bytes
};

}  // namespace hocap::detect
