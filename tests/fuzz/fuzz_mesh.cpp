// A mesh from memory through assimp; the first byte picks the format hint, the rest is the file.
#include "fuzz_support.h"
#include "io/mesh_io.h"

#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hocap;
  if (size < 1) return 0;
  static const char* const kHints[] = {"obj", "ply", "off", "stl"};
  const std::string hint = kHints[data[0] % 4];
  const auto bytes = fuzz::asBytes(data + 1, size - 1);
  const std::vector<std::byte> file(bytes.begin(), bytes.end());
  return fuzz::expectFormatError([&] { (void)io::loadMeshFromMemory(file, hint, "fuzz." + hint); });
}
