// An image message of a bag (sensor_msgs/Image or CompressedImage) turned into colour and
// depth files: the first bytes give the encoding, the size and the step, the rest the pixels.
// capture::BagError is the capture module's FormatError (it names the bag, topic and time, and
// the import turns it into exit 2), so it is an expected answer here too.
#include "fuzz_support.h"
#include "capture/frame_writer.h"

namespace {
template <typename Convert>
void expectBagError(Convert&& convert) {
  hocap::fuzz::expectFormatError([&] {
    try {
      convert();
    } catch (const hocap::capture::BagError&) {
    }
  });
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hocap;
  if (size < 6) return 0;
  static const char* const kEncodings[] = {"rgb8", "bgr8", "rgba8", "bgra8", "mono8", "yuv422", "16UC1", "32FC1", "bayer_rggb8", "mono16"};
  static const char* const kFormats[] = {"jpeg", "png", "rgb8; jpeg compressed bgr8", "16UC1; compressedDepth png", "16UC1; compressedDepth"};
  capture::BagImage im;
  im.compressed = data[0] & 1;
  im.big_endian = data[0] & 2;
  im.encoding = kEncodings[data[1] % 10];
  im.format = kFormats[data[1] % 5];
  im.width = data[2] | (data[3] & 0x0f) << 8;
  im.height = data[4] | (data[3] >> 4) << 8;
  im.step = static_cast<std::uint32_t>(data[5]) * 16u;
  im.data.assign(data + 6, data + size);
  expectBagError([&] { (void)capture::colorSize(im, "fuzz topic"); });
  expectBagError([&] { (void)capture::colorJpeg(im, "fuzz topic", data[0] & 4); });
  expectBagError([&] { (void)capture::depthPng(im, "fuzz topic"); });
  return 0;
}
