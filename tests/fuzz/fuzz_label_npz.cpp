// A HO-Cap label file (label_XXXXXX.npz): read as the GUI reads it (no image size known) and as
// the pipeline does (the camera's 640x480).
#include "fuzz_support.h"
#include "io/annotation_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hocap;
  const auto path = fuzz::writeInput(data, size, "label_000000.npz");
  fuzz::expectFormatError([&] { (void)io::readLabelFrame(path, -1, -1); });
  return fuzz::expectFormatError([&] { (void)io::readLabelFrame(path, 480, 640); });
}
