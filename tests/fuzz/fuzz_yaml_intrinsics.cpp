// calibration/intrinsics/<serial>.yaml.
#include "fuzz_support.h"
#include "io/calibration.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hocap;
  const auto path = fuzz::writeInput(data, size, "037522251142.yaml");
  return fuzz::expectFormatError([&] { (void)io::readIntrinsicsYaml(path); });
}
