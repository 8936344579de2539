// Any npz archive (libzip underneath), every member parsed as npy.
#include "fuzz_support.h"
#include "io/npz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hocap;
  const auto path = fuzz::writeInput(data, size, "fuzz.npz");
  return fuzz::expectFormatError([&] {
    const io::NpzArchive z = io::readNpz(path);
    for (const auto& key : z.keys()) (void)z.at(key, path.string()).shapeString();
  });
}
