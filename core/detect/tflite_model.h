#pragma once
// The parts of a TFLite flatbuffer (schema.fbs of TensorFlow Lite) that the MediaPipe hand
// models use: tensors, constant buffers and operators with their builtin options. OpenCV 4.6
// reads no TFLite, and the schema does not ship in Debian, so this reads the few tables by
// their field numbers instead of generated code.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace hocap::detect {

// A table inside the model's bytes; field(i) are the schema's field numbers (0-based).
class FlatTable {
 public:
  FlatTable() = default;
  FlatTable(const std::vector<std::uint8_t>* bytes, std::size_t pos) : bytes_(bytes), pos_(pos) {}
  bool valid() const { return bytes_ != nullptr; }
  bool has(int field) const { return fieldPos(field) != 0; }
  std::int64_t integer(int field, int byteWidth, std::int64_t fallback) const;  // signed scalar
  float real(int field, float fallback) const;
  FlatTable table(int field) const;
  std::vector<FlatTable> tables(int field) const;
  std::vector<std::int32_t> ints(int field) const;
  std::string string(int field) const;
  // The bytes of a [ubyte] vector: offset and size within the model's bytes.
  std::pair<std::size_t, std::size_t> byteVector(int field) const;

 private:
  std::size_t fieldPos(int field) const;  // 0 when absent
  std::size_t deref(std::size_t at) const;
  std::uint32_t u32(std::size_t at) const;
  const std::vector<std::uint8_t>* bytes_ = nullptr;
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
  // size 0 reads to the end. Throws std::runtime_error naming the file when it is not a model.
  static TfliteModel load(const std::filesystem::path& file, std::size_t offset = 0, std::size_t size = 0);

  std::vector<TfliteTensor> tensors;
  std::vector<TfliteOperator> operators;
  std::vector<int> inputs, outputs;

  // The constant data of a tensor as float (float32 or float16 stored); empty when none.
  std::vector<float> constantFloats(int tensor) const;
  std::vector<std::int32_t> constantInts(int tensor) const;
  bool isConstant(int tensor) const;

 private:
  std::vector<std::uint8_t> bytes_;
  std::vector<std::pair<std::size_t, std::size_t>> buffers_;  // offset, size in bytes_
};

}  // namespace hocap::detect
