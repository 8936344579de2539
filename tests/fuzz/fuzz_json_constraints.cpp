// processed/studio/constraints.json: the annotator's held poses and joints.
#include "fuzz_support.h"
#include "pipeline/constraints.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hocap;
  const auto path = fuzz::writeInput(data, size, "constraints.json");
  return fuzz::expectFormatError([&] {
    const auto c = pipeline::readConstraints(path);
    (void)pipeline::constraintsJson(c);
  });
}
