// A .tar.gz archive, one member looked up by name (how the CGAL demo meshes are read).
#include "fuzz_support.h"
#include "io/tar_gz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hocap;
  const auto path = fuzz::writeInput(data, size, "fuzz.tar.gz");
  return fuzz::expectFormatError([&] { (void)io::readTarGzMember(path, "data/bunny00.off"); });
}
