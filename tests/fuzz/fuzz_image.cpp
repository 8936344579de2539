// A frame image: probed, then decoded as colour, depth and mask are, against a 640x480 camera.
// The first byte picks the flags, the rest is the file.
#include "fuzz_support.h"
#include "io/image_io.h"

#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hocap;
  if (size < 1) return 0;
  const std::vector<unsigned char> bytes(data + 1, data + size);
  fuzz::expectFormatError([&] { (void)io::probeImageBytes(bytes, "fuzz image"); });
  const char* names[] = {"color_000000.jpg", "depth_000000.png", "mask_000000.png"};
  const auto path = fuzz::writeInput(data + 1, size - 1, names[data[0] % 3]);
  return fuzz::expectFormatError([&] {
    switch (data[0] % 3) {
      case 0: (void)io::readColorImage(path); break;
      case 1: (void)io::readDepthImage(path); break;
      default: (void)io::readMaskImage(path); break;
    }
  });
}
