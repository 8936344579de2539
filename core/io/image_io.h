#pragma once
// Frame images of a recording: colour JPEG, depth as uint16 PNG in millimetres (0 = invalid),
// masks as uint8 PNG. probeImage() checks a file's structure and size without decoding it, so
// that `hocap info` can check every frame of a long recording quickly.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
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

// What is ever decoded where the camera's size is not known: a header may claim up to
// 65535 x 65535 (JPEG) or 2^31 x 2^31 (PNG), which the decoder would allocate before reading a
// pixel. These bounds hold the largest image of any rig we know with room to spare.
inline constexpr int kMaxImageSide = 16384;
inline constexpr std::int64_t kMaxImagePixels = std::int64_t{1} << 28;
// The decoded samples (pixels x channels x bytes per sample) the header implies.
inline constexpr std::int64_t kMaxImageSampleBytes = std::int64_t{1} << 30;
// An image file larger than this is not read into memory at all.
inline constexpr std::uintmax_t kMaxImageFileBytes = std::uintmax_t{256} << 20;

// Throws FormatError: missing, not a JPEG/PNG, truncated (no end marker), no size found.
ImageProbe probeImage(const std::filesystem::path& path);
// The same checks on an image held in memory; `source` names it in errors. Every read of the
// header is bounds-checked: any bytes give a probe or a FormatError.
ImageProbe probeImageBytes(const std::vector<unsigned char>& bytes, const std::filesystem::path& source);
// Refuses (FormatError naming `source`) a probed size beyond `limit` (the camera's size, where
// known) or beyond the bounds above.
void checkImageSize(const ImageProbe& probe, std::optional<cv::Size> limit, const std::filesystem::path& source);

// The one way an image is decoded: probed (a truncated file, or one that is not a JPEG/PNG, is
// refused before the decoder half-reads it), its header's size checked as checkImageSize does,
// then cv::imdecode(bytes, flags). An empty result, a cv::Exception or a failed allocation is
// a FormatError naming `source`. `probe`, when given, receives the header's description.
cv::Mat decodeImageBytes(const std::vector<unsigned char>& bytes, int flags, std::optional<cv::Size> limit,
                         const std::filesystem::path& source, ImageProbe* probe = nullptr);
// The whole file (refused beyond kMaxImageFileBytes), then decodeImageBytes.
cv::Mat readImageFile(const std::filesystem::path& path, int flags, std::optional<cv::Size> limit = std::nullopt,
                      ImageProbe* probe = nullptr);

// `limit`: the camera's size; an image larger in either direction is refused.
cv::Mat readColorImage(const std::filesystem::path& path, std::optional<cv::Size> limit = std::nullopt);  // CV_8UC3, BGR
cv::Mat readDepthImage(const std::filesystem::path& path, std::optional<cv::Size> limit = std::nullopt);  // CV_16UC1, mm
cv::Mat readMaskImage(const std::filesystem::path& path, std::optional<cv::Size> limit = std::nullopt);   // CV_8UC1
// PNG bytes of an image, for a stage's outputs (written atomically when the stage succeeds).
std::vector<std::byte> encodePng(const cv::Mat& image);

void writeColorJpeg(const std::filesystem::path& path, const cv::Mat& bgr, int quality = 95);
void writeDepthPng(const std::filesystem::path& path, const cv::Mat& depthMm);
void writeMaskPng(const std::filesystem::path& path, const cv::Mat& mask);

}  // namespace hocap::io
