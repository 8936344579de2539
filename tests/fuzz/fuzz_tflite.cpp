// A TFLite model (FlatBuffers): tensors, operators and options read, constant data unpacked.
#include "fuzz_support.h"
#include "detect/tflite_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hocap;
  const auto path = fuzz::writeInput(data, size, "model.tflite");
  return fuzz::expectFormatError([&] {
    const auto model = detect::TfliteModel::load(path);
    for (std::size_t t = 0; t < model.tensors.size(); ++t) (void)model.constantFloats(static_cast<int>(t));
    for (const auto& op : model.operators)
      if (op.options.valid())
        for (int field = 0; field < 8; ++field) (void)op.options.integer(field, 4, 0);
  });
}
