#include "io/image_io.h"

#include <array>
#include <cstring>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "io/atomic_write.h"
#include "io/format_error.h"
#include "io/npy.h"

namespace hocap::io {
namespace {

std::uint32_t be32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}

// Walks JPEG markers to the first SOF segment; the size lives there.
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
    const std::size_t len = (std::size_t{b[i + 2]} << 8) | b[i + 3];
    if (len < 2 || i + 2 + len > b.size()) throw FormatError(path, "JPEG is corrupt (segment runs past the end)");
    const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof) {
      if (len < 8) throw FormatError(path, "JPEG is corrupt (short frame header)");
      p.bitDepth = b[i + 4];
      p.height = (b[i + 5] << 8) | b[i + 6];
      p.width = (b[i + 7] << 8) | b[i + 8];
      p.channels = b[i + 9];
      if (p.width <= 0 || p.height <= 0) throw FormatError(path, "JPEG has no image size");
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
  if (b.size() < 33 || std::memcmp(b.data(), kSig, 8) != 0 || std::memcmp(b.data() + 12, "IHDR", 4) != 0)
    throw FormatError(path, "PNG is corrupt (bad signature or header)");
  p.width = static_cast<int>(be32(b.data() + 16));
  p.height = static_cast<int>(be32(b.data() + 20));
  p.bitDepth = b[24];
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

std::vector<unsigned char> readAll(const std::filesystem::path& path) {
  auto bytes = readFileBytes(path);
  std::vector<unsigned char> out(bytes.size());
  if (!bytes.empty()) std::memcpy(out.data(), bytes.data(), bytes.size());
  return out;
}

ImageProbe probeBytes(const std::vector<unsigned char>& b, const std::filesystem::path& path) {
  if (b.size() >= 2 && b[0] == 0xFF && b[1] == 0xD8) return probeJpeg(b, path);
  if (b.size() >= 8 && b[0] == 0x89 && b[1] == 'P') return probePng(b, path);
  throw FormatError(path, b.empty() ? "image file is empty" : "not a JPEG or PNG image");
}

cv::Mat decode(const std::filesystem::path& path, int flags, ImageProbe& probe) {
  const auto bytes = readAll(path);
  probe = probeBytes(bytes, path);  // refuse truncated files before the decoder half-reads them
  cv::Mat img = cv::imdecode(bytes, flags);
  if (img.empty()) throw FormatError(path, "image cannot be decoded");
  return img;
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

ImageProbe probeImage(const std::filesystem::path& path) {
  // Only the head and the tail are needed; reading them is far cheaper than a full decode.
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(path, std::filesystem::exists(path) ? "cannot be opened" : "file is missing");
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::size_t>(in.tellg());
  constexpr std::size_t kHead = 65536;
  if (size <= 2 * kHead) return probeBytes(readAll(path), path);
  std::vector<unsigned char> head(kHead), tail(16);
  in.seekg(0);
  in.read(reinterpret_cast<char*>(head.data()), kHead);
  in.seekg(static_cast<std::streamoff>(size - tail.size()));
  in.read(reinterpret_cast<char*>(tail.data()), static_cast<std::streamsize>(tail.size()));
  // Splice head and tail: the marker walk stops at the frame header, well inside the head.
  std::vector<unsigned char> spliced = head;
  spliced.insert(spliced.end(), tail.begin(), tail.end());
  if (spliced[0] == 0xFF && spliced[1] == 0xD8) {
    if (tail[14] != 0xFF || tail[15] != 0xD9) throw FormatError(path, "JPEG is truncated or corrupt (no end-of-image marker)");
    spliced.resize(kHead);
    spliced.push_back(0xFF);
    spliced.push_back(0xD9);
  }
  return probeBytes(spliced, path);
}

cv::Mat readColorImage(const std::filesystem::path& path) {
  ImageProbe probe;
  return decode(path, cv::IMREAD_COLOR, probe);
}

cv::Mat readDepthImage(const std::filesystem::path& path) {
  ImageProbe probe;
  cv::Mat img = decode(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE, probe);
  if (probe.format != ImageFormat::Png || img.type() != CV_16UC1)
    throw FormatError(path, "depth must be a single-channel 16-bit PNG (millimetres)");
  return img;
}

cv::Mat readMaskImage(const std::filesystem::path& path) {
  ImageProbe probe;
  cv::Mat img = decode(path, cv::IMREAD_GRAYSCALE, probe);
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
