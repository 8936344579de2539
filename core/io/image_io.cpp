#include "io/image_io.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <fstream>
#include <new>
#include <string>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "io/atomic_write.h"
#include "io/format_error.h"

namespace hocap::io {
namespace {

std::uint32_t be32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}

std::string sizeText(int width, int height) { return std::to_string(width) + "x" + std::to_string(height); }

// Walks JPEG markers to the first SOF segment; the size lives there. Every read below is
// inside `b`: the loop keeps 4 bytes in hand and a segment is taken only when it fits.
ImageProbe probeJpeg(const std::vector<unsigned char>& b, const std::filesystem::path& path) {
  ImageProbe p;
  p.format = ImageFormat::Jpeg;
  if (b.size() < 4 || b[b.size() - 2] != 0xFF || b[b.size() - 1] != 0xD9)
    throw FormatError(path, "JPEG is truncated or corrupt (no end-of-image marker)");
  std::size_t i = 2;
  while (i + 4 <= b.size()) {
    if (b[i] != 0xFF) throw FormatError(path, "JPEG is corrupt (bad marker at byte " + std::to_string(i) + ")");
    const unsigned char marker = b[i + 1];
    if (marker == 0xFF) { ++i; continue; }
    if (marker == 0xD8 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) { i += 2; continue; }
    if (marker == 0xD9) break;  // the image ended before any frame header
    const std::size_t len = (std::size_t{b[i + 2]} << 8) | b[i + 3];
    if (len < 2 || len > b.size() - i - 2) throw FormatError(path, "JPEG is corrupt (segment runs past the end)");
    const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof) {
      if (len < 8) throw FormatError(path, "JPEG is corrupt (short frame header)");
      p.bitDepth = b[i + 4];
      p.height = (b[i + 5] << 8) | b[i + 6];
      p.width = (b[i + 7] << 8) | b[i + 8];
      p.channels = b[i + 9];
      if (p.width <= 0 || p.height <= 0) throw FormatError(path, "JPEG has no image size");
      if (p.channels < 1 || p.channels > 4 || p.bitDepth < 1)
        throw FormatError(path, "JPEG is corrupt (" + std::to_string(p.channels) + " components of " + std::to_string(p.bitDepth) + " bits)");
      return p;
    }
    if (marker == 0xDA) break;  // scan data before any frame header
    i += 2 + len;
  }
  throw FormatError(path, "JPEG is corrupt (no frame header)");
}

ImageProbe probePng(const std::vector<unsigned char>& b, const std::filesystem::path& path) {
  static constexpr unsigned char kSig[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  ImageProbe p;
  p.format = ImageFormat::Png;
  // The signature, then the IHDR chunk (length 13) first: 8 + 4 + 4 + 13 + 4 (CRC) bytes.
  if (b.size() < 33 || std::memcmp(b.data(), kSig, 8) != 0 || be32(b.data() + 8) != 13 || std::memcmp(b.data() + 12, "IHDR", 4) != 0)
    throw FormatError(path, "PNG is corrupt (bad signature or header)");
  // The PNG specification caps both sides at 2^31 - 1, which keeps them inside int.
  const std::uint32_t width = be32(b.data() + 16), height = be32(b.data() + 20);
  if (width == 0 || height == 0 || width > 0x7FFFFFFFu || height > 0x7FFFFFFFu)
    throw FormatError(path, "PNG has an invalid size " + std::to_string(width) + "x" + std::to_string(height));
  p.width = static_cast<int>(width);
  p.height = static_cast<int>(height);
  p.bitDepth = b[24];
  if (p.bitDepth != 1 && p.bitDepth != 2 && p.bitDepth != 4 && p.bitDepth != 8 && p.bitDepth != 16)
    throw FormatError(path, "PNG has an invalid bit depth " + std::to_string(p.bitDepth));
  switch (b[25]) {
    case 0: p.channels = 1; break;
    case 2: p.channels = 3; break;
    case 3: p.channels = 1; break;
    case 4: p.channels = 2; break;
    case 6: p.channels = 4; break;
    default: throw FormatError(path, "PNG has an unknown colour type");
  }
  // The IEND chunk closes every complete PNG: a file cut short lacks it.
  if (b.size() < 45 || std::memcmp(b.data() + b.size() - 8, "IEND", 4) != 0)
    throw FormatError(path, "PNG is truncated or corrupt (no IEND chunk)");
  return p;
}

// The file's bytes, refused before any allocation when the file is larger than an image can be.
std::vector<unsigned char> readImageBytes(const std::filesystem::path& path) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw FormatError(path, std::filesystem::exists(path) ? "cannot be read" : "file is missing");
  if (size > kMaxImageFileBytes)
    throw FormatError(path, "image file of " + std::to_string(size) + " bytes is larger than the " + std::to_string(kMaxImageFileBytes >> 20) +
                                " MiB an image may have");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(path, "cannot be opened");
  std::vector<unsigned char> out(static_cast<std::size_t>(size));
  if (size > 0 && !in.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(size)))
    throw FormatError(path, "read failed");
  return out;
}

ImageProbe probeBytes(const std::vector<unsigned char>& b, const std::filesystem::path& path) {
  if (b.size() >= 2 && b[0] == 0xFF && b[1] == 0xD8) return probeJpeg(b, path);
  if (b.size() >= 8 && b[0] == 0x89 && b[1] == 'P') return probePng(b, path);
  throw FormatError(path, b.empty() ? "image file is empty" : "not a JPEG or PNG image");
}

void writeEncoded(const std::filesystem::path& path, const cv::Mat& img, const char* ext, const std::vector<int>& params) {
  std::vector<unsigned char> buf;
  if (!cv::imencode(ext, img, buf, params)) throw FormatError(path, std::string("cannot encode image as ") + ext);
  writeFileAtomic(path, std::as_bytes(std::span<const unsigned char>(buf)));
}

}  // namespace

ImageProbe probeImageBytes(const std::vector<unsigned char>& bytes, const std::filesystem::path& source) {
  return probeBytes(bytes, source);
}

void checkImageSize(const ImageProbe& p, std::optional<cv::Size> limit, const std::filesystem::path& source) {
  const std::string size = sizeText(p.width, p.height);
  if (p.width <= 0 || p.height <= 0) throw FormatError(source, "image has no size (" + size + ")");
  // A camera whose size is unknown (0x0) limits nothing: the general bounds still hold.
  if (limit && limit->width > 0 && limit->height > 0 && (p.width > limit->width || p.height > limit->height))
    throw FormatError(source, "image of " + size + " is larger than its camera's " + sizeText(limit->width, limit->height));
  const std::int64_t pixels = std::int64_t{p.width} * p.height;
  if (p.width > kMaxImageSide || p.height > kMaxImageSide || pixels > kMaxImagePixels)
    throw FormatError(source, "image of " + size + " is beyond the largest decoded (" + sizeText(kMaxImageSide, kMaxImageSide) + ", " +
                                  std::to_string(kMaxImagePixels) + " pixels)");
  // pixels <= 2^28, channels < 256, 2 bytes: far inside int64.
  const std::int64_t samples = pixels * std::max(1, p.channels) * (p.bitDepth > 8 ? 2 : 1);
  if (samples > kMaxImageSampleBytes)
    throw FormatError(source, "image of " + size + " with " + std::to_string(p.channels) + " channels of " + std::to_string(p.bitDepth) +
                                  " bits needs more than " + std::to_string(kMaxImageSampleBytes >> 20) + " MiB to decode");
}

cv::Mat decodeImageBytes(const std::vector<unsigned char>& bytes, int flags, std::optional<cv::Size> limit,
                         const std::filesystem::path& source, ImageProbe* probeOut) {
  const ImageProbe probe = probeBytes(bytes, source);  // refuse truncated files before the decoder half-reads them
  checkImageSize(probe, limit, source);
  if (probeOut) *probeOut = probe;
  cv::Mat img;
  // OpenCV's own bound (OPENCV_IO_MAX_IMAGE_PIXELS, read when the library loads) fails with a
  // cv::Exception, as do its decoders on some corrupt data: all of it is this file's fault.
  try {
    img = cv::imdecode(bytes, flags);
  } catch (const cv::Exception& e) {
    throw FormatError(source, "image cannot be decoded (" + e.err + ")");
  } catch (const std::bad_alloc&) {
    throw FormatError(source, "image of " + sizeText(probe.width, probe.height) + " is too large to decode");
  }
  if (img.empty()) throw FormatError(source, "image cannot be decoded");
  return img;
}

cv::Mat readImageFile(const std::filesystem::path& path, int flags, std::optional<cv::Size> limit, ImageProbe* probe) {
  return decodeImageBytes(readImageBytes(path), flags, limit, path, probe);
}

ImageProbe probeImage(const std::filesystem::path& path) {
  // Only the head and the tail are needed; reading them is far cheaper than a full decode.
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(path, std::filesystem::exists(path) ? "cannot be opened" : "file is missing");
  in.seekg(0, std::ios::end);
  const std::streamoff end = in.tellg();
  if (end < 0) throw FormatError(path, "cannot be read");
  const auto size = static_cast<std::size_t>(end);
  constexpr std::size_t kHead = 65536;
  if (size <= 2 * kHead) return probeBytes(readImageBytes(path), path);
  std::vector<unsigned char> head(kHead), tail(16);
  in.seekg(0);
  in.read(reinterpret_cast<char*>(head.data()), kHead);
  in.seekg(static_cast<std::streamoff>(size - tail.size()));
  in.read(reinterpret_cast<char*>(tail.data()), static_cast<std::streamsize>(tail.size()));
  if (!in) throw FormatError(path, "read failed");
  // Splice head and tail: the marker walk stops at the frame header, well inside the head.
  std::vector<unsigned char> spliced = head;
  spliced.insert(spliced.end(), tail.begin(), tail.end());
  if (spliced[0] == 0xFF && spliced[1] == 0xD8) {
    if (tail[14] != 0xFF || tail[15] != 0xD9) throw FormatError(path, "JPEG is truncated or corrupt (no end-of-image marker)");
    spliced.resize(kHead);
    spliced.push_back(0xFF);
    spliced.push_back(0xD9);
    try {
      return probeBytes(spliced, path);
    } catch (const FormatError&) {
      // Metadata segments (EXIF, ICC) can push the frame header past the head: walk it all.
      return probeBytes(readImageBytes(path), path);
    }
  }
  return probeBytes(spliced, path);
}

cv::Mat readColorImage(const std::filesystem::path& path, std::optional<cv::Size> limit) {
  return readImageFile(path, cv::IMREAD_COLOR, limit);
}

cv::Mat readDepthImage(const std::filesystem::path& path, std::optional<cv::Size> limit) {
  ImageProbe probe;
  cv::Mat img = readImageFile(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE, limit, &probe);
  if (probe.format != ImageFormat::Png || img.type() != CV_16UC1)
    throw FormatError(path, "depth must be a single-channel 16-bit PNG (millimetres)");
  return img;
}

cv::Mat readMaskImage(const std::filesystem::path& path, std::optional<cv::Size> limit) {
  cv::Mat img = readImageFile(path, cv::IMREAD_GRAYSCALE, limit);
  if (img.type() != CV_8UC1) throw FormatError(path, "mask must be an 8-bit single-channel image");
  return img;
}

void writeColorJpeg(const std::filesystem::path& path, const cv::Mat& bgr, int quality) {
  writeEncoded(path, bgr, ".jpg", {cv::IMWRITE_JPEG_QUALITY, quality});
}

void writeDepthPng(const std::filesystem::path& path, const cv::Mat& depthMm) {
  if (depthMm.type() != CV_16UC1) throw FormatError(path, "depth to write must be CV_16UC1");
  writeEncoded(path, depthMm, ".png", {cv::IMWRITE_PNG_COMPRESSION, 1});
}

void writeMaskPng(const std::filesystem::path& path, const cv::Mat& mask) {
  if (mask.type() != CV_8UC1) throw FormatError(path, "mask to write must be CV_8UC1");
  writeEncoded(path, mask, ".png", {cv::IMWRITE_PNG_COMPRESSION, 3});
}

std::vector<std::byte> encodePng(const cv::Mat& image) {
  std::vector<unsigned char> png;
  cv::imencode(".png", image, png);
  std::vector<std::byte> bytes(png.size());
  std::memcpy(bytes.data(), png.data(), png.size());
  return bytes;
}

}  // namespace hocap::io
