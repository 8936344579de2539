// calibration/extrinsics/extrinsics_<date>.yaml, and the subject's MANO betas file.
#include "fuzz_support.h"
#include "io/calibration.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hocap;
  const auto path = fuzz::writeInput(data, size, "extrinsics_20231014.yaml");
  io::Problems problems;
  fuzz::expectFormatError([&] { (void)io::readExtrinsicsYaml(path, &problems); });
  return fuzz::expectFormatError([&] { (void)io::readManoBetasYaml(path); });
}
