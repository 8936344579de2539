// The validation labels JSON of `hocap eval --labels` and the label store's import.
#include "fuzz_support.h"
#include "eval/reference_2d.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hocap;
  const auto path = fuzz::writeInput(data, size, "labels.json");
  return fuzz::expectFormatError([&] { (void)eval::readLabelsFile(path); });
}
