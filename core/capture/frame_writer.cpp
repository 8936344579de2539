#include "capture/frame_writer.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/depth_png.h"
#include "io/format_error.h"
#include "io/image_io.h"

namespace hocap::capture {
namespace {

bool isJpegFormat(const std::string& format) {
  // image_transport writes "jpeg" or "<encoding>; jpeg compressed <encoding>"
  return format.find("jpeg") != std::string::npos || format.find("jpg") != std::string::npos;
}

// The raw pixels as a Mat over the message's bytes, with its rows `step` apart.
cv::Mat rawView(const BagImage& im, int type, int bytesPerPixel, const std::string& where) {
  if (im.width <= 0 || im.height <= 0) throw BagError(where + ": image has no size (" + std::to_string(im.width) + "x" + std::to_string(im.height) + ")");
  const std::size_t row = static_cast<std::size_t>(im.width) * static_cast<std::size_t>(bytesPerPixel);
  if (im.step < row) throw BagError(where + ": step " + std::to_string(im.step) + " is shorter than a row of " + std::to_string(row) + " bytes");
  if (im.data.size() < static_cast<std::size_t>(im.step) * static_cast<std::size_t>(im.height))
    throw BagError(where + ": " + std::to_string(im.data.size()) + " bytes of pixels, but " + std::to_string(im.height) + " rows of " +
                   std::to_string(im.step) + " need " + std::to_string(static_cast<std::size_t>(im.step) * static_cast<std::size_t>(im.height)));
  return cv::Mat(im.height, im.width, type, const_cast<std::uint8_t*>(im.data.data()), im.step);
}

// Through io::decodeImageBytes: a cut-off image is refused before the decoder half-reads it,
// a header claiming more than any camera has is refused before the decoder allocates it, and
// the decoder's own exceptions become this message's error.
cv::Mat decodeCompressed(const BagImage& im, int flags, const std::string& where) {
  try {
    return io::decodeImageBytes(im.data, flags, std::nullopt, where);
  } catch (const io::FormatError& e) {
    throw BagError(where + ": compressed image (" + im.format + ") " + e.detail());
  }
}

}  // namespace

cv::Mat colorImage(const BagImage& im, const std::string& where) {
  if (im.compressed) {
    if (!isJpegFormat(im.format) && im.format.find("png") == std::string::npos)
      throw BagError(where + ": unknown compressed colour format '" + im.format + "' (expected jpeg or png)");
    return decodeCompressed(im, cv::IMREAD_COLOR, where);
  }
  const std::string& e = im.encoding;
  cv::Mat bgr;
  if (e == "bgr8") bgr = rawView(im, CV_8UC3, 3, where).clone();
  else if (e == "rgb8") cv::cvtColor(rawView(im, CV_8UC3, 3, where), bgr, cv::COLOR_RGB2BGR);
  else if (e == "bgra8") cv::cvtColor(rawView(im, CV_8UC4, 4, where), bgr, cv::COLOR_BGRA2BGR);
  else if (e == "rgba8") cv::cvtColor(rawView(im, CV_8UC4, 4, where), bgr, cv::COLOR_RGBA2BGR);
  else if (e == "mono8" || e == "8UC1") cv::cvtColor(rawView(im, CV_8UC1, 1, where), bgr, cv::COLOR_GRAY2BGR);
  else if (e == "yuv422" || e == "uyvy") cv::cvtColor(rawView(im, CV_8UC2, 2, where), bgr, cv::COLOR_YUV2BGR_UYVY);
  else if (e == "yuyv" || e == "yuv422_yuy2") cv::cvtColor(rawView(im, CV_8UC2, 2, where), bgr, cv::COLOR_YUV2BGR_YUYV);
  else throw BagError(where + ": unknown colour encoding '" + e + "' (expected rgb8, bgr8, rgba8, bgra8, mono8, yuv422 or yuyv)");
  return bgr;
}

cv::Mat depthMillimetres(const BagImage& im, const std::string& where) {
  if (im.compressed) {
    // image_transport's compressedDepth: a 12-byte header (format enum + two floats) before a
    // PNG of the 16-bit depth. Its 32-bit variant quantises inverse depth: not millimetres.
    if (im.format.find("compressedDepth") == std::string::npos || im.format.find("16UC1") == std::string::npos)
      throw BagError(where + ": unknown compressed depth format '" + im.format + "' (expected raw 16UC1 or 32FC1, or compressedDepth png of 16UC1)");
    if (im.data.size() < 12) throw BagError(where + ": compressedDepth image is truncated");
    BagImage png = im;
    png.data.assign(im.data.begin() + 12, im.data.end());
    cv::Mat d = decodeCompressed(png, cv::IMREAD_UNCHANGED, where);
    if (d.type() != CV_16UC1) throw BagError(where + ": compressedDepth image is not 16-bit");
    return d;
  }
  const std::string& e = im.encoding;
  if (e == "16UC1" || e == "mono16") {
    cv::Mat d = rawView(im, CV_16UC1, 2, where).clone();
    const bool hostBig = std::endian::native == std::endian::big;
    if (im.big_endian != hostBig)
      for (int r = 0; r < d.rows; ++r)
        for (auto* p = d.ptr<std::uint16_t>(r), *end = p + d.cols; p != end; ++p) *p = static_cast<std::uint16_t>((*p >> 8) | (*p << 8));
    return d;
  }
  if (e == "32FC1") {
    cv::Mat m = rawView(im, CV_32FC1, 4, where).clone();
    if (im.big_endian != (std::endian::native == std::endian::big))
      for (int r = 0; r < m.rows; ++r)
        for (auto* p = m.ptr<std::uint32_t>(r), *end = p + m.cols; p != end; ++p) *p = __builtin_bswap32(*p);
    cv::Mat mm(m.size(), CV_16UC1);
    for (int r = 0; r < m.rows; ++r) {
      const float* src = m.ptr<float>(r);
      auto* dst = mm.ptr<std::uint16_t>(r);
      for (int c = 0; c < m.cols; ++c) {
        // NaN, inf, <= 0 and beyond uint16's 65.535 m are "no depth", as 0 is in HO-Cap.
        const float v = src[c] * 1000.0f;
        dst[c] = std::isfinite(v) && v > 0.5f && v < 65535.5f ? static_cast<std::uint16_t>(std::lround(v)) : 0;
      }
    }
    return mm;
  }
  throw BagError(where + ": unknown depth encoding '" + e + "' (expected 16UC1 in mm or 32FC1 in m)");
}

std::vector<unsigned char> colorJpeg(const BagImage& im, const std::string& where, bool passthrough, int quality) {
  if (im.compressed && isJpegFormat(im.format) && passthrough) {
    // Written as it is, but only an image that a reader of the recording can decode.
    try {
      io::checkImageSize(io::probeImageBytes(im.data, where), std::nullopt, where);
    } catch (const io::FormatError& e) {
      throw BagError(where + ": compressed image (" + im.format + ") " + e.detail());
    }
    return std::vector<unsigned char>(im.data.begin(), im.data.end());
  }
  std::vector<unsigned char> out;
  if (!cv::imencode(".jpg", colorImage(im, where), out, {cv::IMWRITE_JPEG_QUALITY, quality}))
    throw BagError(where + ": cannot encode as JPEG");
  return out;
}

std::vector<unsigned char> depthPng(const BagImage& im, const std::string& where) {
  return io::encodeDepthPng(depthMillimetres(im, where));
}

std::vector<unsigned char> depthPngOpenCv(const BagImage& im, const std::string& where) {
  std::vector<unsigned char> out;
  if (!cv::imencode(".png", depthMillimetres(im, where), out, {cv::IMWRITE_PNG_COMPRESSION, 1}))
    throw BagError(where + ": cannot encode as PNG");
  return out;
}

cv::Size colorSize(const BagImage& im, const std::string& where) {
  if (!im.compressed) return {im.width, im.height};
  try {
    const auto probe = io::probeImageBytes(im.data, where);
    io::checkImageSize(probe, std::nullopt, where);
    return {probe.width, probe.height};
  } catch (const io::FormatError& e) {
    throw BagError(where + ": compressed image (" + im.format + ") " + e.detail());
  }
}

}  // namespace hocap::capture
