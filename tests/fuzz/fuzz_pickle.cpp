// pickle: parse, then pickleArray and pickleDenseMatrix on every value of the root dict (and
// the root itself), as the MANO loader asks for its arrays.
#include "fuzz_support.h"
#include "io/pickle.h"

namespace {
void tryValue(const hocap::io::PickleValue& v) {
  using namespace hocap;
  (void)v.describe();
  if (v.isText()) (void)v.text();
  fuzz::expectFormatError([&] { (void)io::pickleArray(v, "fuzz.pkl", "value"); });
  fuzz::expectFormatError([&] { (void)io::pickleDenseMatrix(v, "fuzz.pkl", "value"); });
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hocap;
  return fuzz::expectFormatError([&] {
    const io::Pickle p = io::parsePickle(fuzz::asBytes(data, size), "fuzz.pkl");
    tryValue(p.root());
    for (const auto& [key, value] : p.root().entries) {
      if (key) (void)key->describe();
      if (value) tryValue(*value);
    }
    for (const auto* item : p.root().items)
      if (item) tryValue(*item);
  });
}
