// meta.yaml of a recording.
#include "fuzz_support.h"
#include "io/sequence_meta.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hocap;
  const auto path = fuzz::writeInput(data, size, "meta.yaml");
  return fuzz::expectFormatError([&] { (void)io::readMetaYaml(path); });
}
