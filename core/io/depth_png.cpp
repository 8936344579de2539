#include "io/depth_png.h"

#include <libdeflate.h>

#include <memory>
#include <stdexcept>

namespace hocap::io {
namespace {

void put32(std::vector<unsigned char>& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<unsigned char>(v >> shift));
}

// A PNG chunk: length, type, data, and the CRC of type + data.
void chunk(std::vector<unsigned char>& out, const char* type, const unsigned char* data, std::size_t n) {
  put32(out, static_cast<std::uint32_t>(n));
  const std::size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  if (n) out.insert(out.end(), data, data + n);
  put32(out, libdeflate_crc32(0, out.data() + start, n + 4));
}

struct CompressorDeleter {
  void operator()(libdeflate_compressor* c) const { libdeflate_free_compressor(c); }
};

}  // namespace

std::vector<unsigned char> encodeDepthPng(const cv::Mat& depth) {
  if (depth.type() != CV_16UC1 || depth.empty()) throw std::invalid_argument("encodeDepthPng: expected a non-empty CV_16UC1 image");
  const int w = depth.cols, h = depth.rows;
  const std::size_t rowBytes = 2 * static_cast<std::size_t>(w) + 1;
  std::vector<unsigned char> filtered(rowBytes * static_cast<std::size_t>(h));
  for (int r = 0; r < h; ++r) {
    unsigned char* out = filtered.data() + rowBytes * static_cast<std::size_t>(r);
    const auto* px = depth.ptr<std::uint16_t>(r);
    out[0] = 1;  // filter type Sub: each byte minus the same byte of the pixel to its left
    std::uint16_t left = 0;
    for (int c = 0; c < w; ++c) {
      const std::uint16_t v = px[c];  // PNG stores 16-bit samples big-endian
      out[1 + 2 * c] = static_cast<unsigned char>((v >> 8) - (left >> 8));
      out[2 + 2 * c] = static_cast<unsigned char>((v & 0xFF) - (left & 0xFF));
      left = v;
    }
  }
  // A compressor per thread: allocating one costs more than compressing a small image.
  thread_local std::unique_ptr<libdeflate_compressor, CompressorDeleter> compressor(libdeflate_alloc_compressor(1));
  if (!compressor) throw std::runtime_error("encodeDepthPng: libdeflate cannot allocate a compressor");
  std::vector<unsigned char> idat(libdeflate_zlib_compress_bound(compressor.get(), filtered.size()));
  const std::size_t n = libdeflate_zlib_compress(compressor.get(), filtered.data(), filtered.size(), idat.data(), idat.size());
  if (n == 0) throw std::runtime_error("encodeDepthPng: compression failed");
  std::vector<unsigned char> png = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  png.reserve(n + 64);
  unsigned char ihdr[13] = {};
  for (int i = 0; i < 4; ++i) {
    ihdr[i] = static_cast<unsigned char>(static_cast<std::uint32_t>(w) >> (24 - 8 * i));
    ihdr[4 + i] = static_cast<unsigned char>(static_cast<std::uint32_t>(h) >> (24 - 8 * i));
  }
  ihdr[8] = 16;  // bit depth; colour type 0 (grey), deflate, adaptive filtering method, no interlace
  chunk(png, "IHDR", ihdr, sizeof ihdr);
  chunk(png, "IDAT", idat.data(), n);
  chunk(png, "IEND", nullptr, 0);
  return png;
}

}  // namespace hocap::io
