// MANO loader: a model file (a pickle of a dict of arrays, a sparse matrix and chumpy objects)
// read through loadManoModel with its shape checks, for either side.
#include "fuzz_support.h"
#include "hands/mano_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hocap;
  const auto path = fuzz::writeInput(data, size, "MANO_RIGHT.pkl");
  return fuzz::expectFormatError([&] { (void)hands::loadManoModel(path, hands::HandSide::Right); });
}
