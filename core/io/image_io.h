#pragma once
// Frame images of a recording: colour JPEG, depth as uint16 PNG in millimetres (0 = invalid),
// masks as uint8 PNG. probeImage() checks a file's structure and size without decoding it, so
// that `hocap info` can check every frame of a long recording quickly.
#include <cstddef>
#include <filesystem>
#include <vector>
#include <opencv2/core.hpp>

namespace hocap::io {

enum class ImageFormat { Jpeg, Png };

struct ImageProbe {
  ImageFormat format = ImageFormat::Jpeg;
  int width = 0;
  int height = 0;
  int channels = 0;
  int bitDepth = 0;  // per channel
};

// Throws FormatError: missing, not a JPEG/PNG, truncated (no end marker), no size found.
ImageProbe probeImage(const std::filesystem::path& path);
// The same checks on an image held in memory; `source` names it in errors.
ImageProbe probeImageBytes(const std::vector<unsigned char>& bytes, const std::filesystem::path& source);

cv::Mat readColorImage(const std::filesystem::path& path);  // CV_8UC3, BGR
cv::Mat readDepthImage(const std::filesystem::path& path);  // CV_16UC1, mm
cv::Mat readMaskImage(const std::filesystem::path& path);   // CV_8UC1
// PNG bytes of an image, for a stage's outputs (written atomically when the stage succeeds).
std::vector<std::byte> encodePng(const cv::Mat& image);

void writeColorJpeg(const std::filesystem::path& path, const cv::Mat& bgr, int quality = 95);
void writeDepthPng(const std::filesystem::path& path, const cv::Mat& depthMm);
void writeMaskPng(const std::filesystem::path& path, const cv::Mat& mask);

}  // namespace hocap::io
