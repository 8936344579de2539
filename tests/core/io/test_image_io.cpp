// Frame images: probe sizes without decoding, refuse truncated files, depth stays 16-bit mm.
#include <QtTest>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/format_error.h"
#include "io/image_io.h"
#include "test_support.h"

using namespace hocap;

class TestImageIo : public QObject {
  Q_OBJECT
 private slots:
  void colorRoundTripAndProbe();
  void depthIsSixteenBitMillimetres();
  void truncatedJpegRefused();
  void largeJpegProbedFromHeadAndTail();
  void notAnImage();
  void pngHeaderBeyondBoundsRefused();
  void jpegHeaderBeyondBoundsRefused();
  void imageLargerThanItsCameraRefused();
  void hostileHeaderBytesProbed();
};

namespace {

// CRC-32 of PNG chunks (ISO 3309), so that a crafted header passes libpng's own check and
// only our bounds stand between it and the decoder.
std::uint32_t crc32(const unsigned char* p, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c ^ 0xFFFFFFFFu;
}

void putBe32(std::vector<unsigned char>& b, std::size_t at, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) b[at + static_cast<std::size_t>(k)] = static_cast<unsigned char>(v >> (24 - 8 * k));
}

// A real small PNG whose IHDR then claims width x height (with a correct CRC).
std::vector<unsigned char> pngClaiming(std::uint32_t width, std::uint32_t height, int type = CV_8UC1) {
  std::vector<unsigned char> png;
  cv::imencode(".png", cv::Mat(4, 4, type, cv::Scalar::all(7)), png);
  putBe32(png, 16, width);
  putBe32(png, 20, height);
  putBe32(png, 29, crc32(png.data() + 12, 17));
  return png;
}

// A real small JPEG whose frame header then claims width x height.
std::vector<unsigned char> jpegClaiming(int width, int height) {
  std::vector<unsigned char> jpg;
  cv::imencode(".jpg", cv::Mat(16, 16, CV_8UC3, cv::Scalar(1, 2, 3)), jpg);
  for (std::size_t i = 2; i + 9 < jpg.size(); ++i)
    if (jpg[i] == 0xFF && jpg[i + 1] == 0xC0) {
      jpg[i + 5] = static_cast<unsigned char>(height >> 8), jpg[i + 6] = static_cast<unsigned char>(height);
      jpg[i + 7] = static_cast<unsigned char>(width >> 8), jpg[i + 8] = static_cast<unsigned char>(width);
      return jpg;
    }
  return {};
}

void writeBytes(const std::filesystem::path& path, const std::vector<unsigned char>& b) {
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// The FormatError's text, or what else was thrown (which fails the caller's check).
template <typename F>
QString formatError(F&& f) {
  try {
    f();
  } catch (const io::FormatError& e) {
    return QString::fromStdString(e.what());
  } catch (const std::exception& e) {
    return QStringLiteral("NOT A FormatError: ") + e.what();
  }
  return QStringLiteral("NOTHING THROWN");
}

}  // namespace

void TestImageIo::colorRoundTripAndProbe() {
  test::TempDir dir("img");
  cv::Mat bgr(480, 640, CV_8UC3, cv::Scalar(10, 200, 30));
  cv::circle(bgr, {320, 240}, 50, cv::Scalar(255, 0, 0), -1);
  const auto path = dir.path() / "color_000000.jpg";
  io::writeColorJpeg(path, bgr);
  const auto p = io::probeImage(path);
  QVERIFY(p.format == io::ImageFormat::Jpeg);
  QCOMPARE(p.width, 640);
  QCOMPARE(p.height, 480);
  QCOMPARE(p.channels, 3);
  const cv::Mat back = io::readColorImage(path);
  QCOMPARE(back.size(), bgr.size());
  // Lossy (chroma is subsampled at the circle's edge), but the same picture on average.
  QVERIFY(cv::norm(back, bgr, cv::NORM_L1) / static_cast<double>(bgr.total() * 3) < 3.0);
}

void TestImageIo::depthIsSixteenBitMillimetres() {
  test::TempDir dir("depth");
  cv::Mat depth(480, 640, CV_16UC1);
  for (int r = 0; r < depth.rows; ++r)
    for (int c = 0; c < depth.cols; ++c) depth.at<std::uint16_t>(r, c) = static_cast<std::uint16_t>(300 + r + c * 7);
  const auto path = dir.path() / "depth_000000.png";
  io::writeDepthPng(path, depth);
  const auto p = io::probeImage(path);
  QCOMPARE(p.bitDepth, 16);
  QCOMPARE(p.channels, 1);
  const cv::Mat back = io::readDepthImage(path);
  QCOMPARE(cv::norm(back, depth, cv::NORM_INF), 0.0);  // lossless
  const auto r = test::runPython("import sys; from PIL import Image; import numpy as np; a = np.array(Image.open(sys.argv[1])); "
                                 "assert a.dtype == np.uint16 or a.dtype == np.int32, a.dtype; assert a[479, 639] == 300 + 479 + 639 * 7, a[479, 639]",
                                 {QString::fromStdString(path.string())});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  // A colour PNG is no depth image.
  io::writeMaskPng(dir.path() / "mask.png", cv::Mat(4, 4, CV_8UC1, cv::Scalar(1)));
  QVERIFY_THROWS_EXCEPTION(io::FormatError, io::readDepthImage(dir.path() / "mask.png"));
}

void TestImageIo::truncatedJpegRefused() {
  test::TempDir dir("jpg-trunc");
  cv::Mat bgr(480, 640, CV_8UC3);
  cv::randu(bgr, 0, 255);
  const auto path = dir.path() / "color_000003.jpg";
  io::writeColorJpeg(path, bgr);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 1000);
  try {
    io::readColorImage(path);
    QFAIL("truncated JPEG decoded");
  } catch (const io::FormatError& e) {
    QVERIFY2(QString(e.what()).contains("color_000003.jpg") && QString(e.what()).contains("truncated"), e.what());
  }
  QVERIFY_THROWS_EXCEPTION(io::FormatError, io::probeImage(path));
}

void TestImageIo::largeJpegProbedFromHeadAndTail() {
  test::TempDir dir("jpg-large");
  cv::Mat bgr(720, 1280, CV_8UC3);
  cv::randu(bgr, 0, 255);  // noise: a JPEG of several hundred kB, beyond the probe's head
  const auto path = dir.path() / "pv.jpg";
  io::writeColorJpeg(path, bgr);
  QVERIFY(std::filesystem::file_size(path) > 200000);
  const auto p = io::probeImage(path);
  QCOMPARE(p.width, 1280);
  QCOMPARE(p.height, 720);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 10);
  QVERIFY_THROWS_EXCEPTION(io::FormatError, io::probeImage(path));
}

void TestImageIo::notAnImage() {
  test::TempDir dir("not-img");
  test::writeText(dir.path() / "x.jpg", "hello");
  QVERIFY_THROWS_EXCEPTION(io::FormatError, io::probeImage(dir.path() / "x.jpg"));
  test::writeText(dir.path() / "e.png", "");
  QVERIFY_THROWS_EXCEPTION(io::FormatError, io::readMaskImage(dir.path() / "e.png"));
  QVERIFY_THROWS_EXCEPTION(io::FormatError, io::probeImage(dir.path() / "absent.png"));
}

// A header claiming 40000 x 30000 (1.2 gigapixels): OpenCV's decoder would assert (a
// cv::Exception, not a FormatError) or, under its own bound, allocate gigabytes before reading
// a row. Refused from the header, naming the file.
void TestImageIo::pngHeaderBeyondBoundsRefused() {
  test::TempDir dir("png-huge");
  const auto path = dir.path() / "mask_000000.png";
  writeBytes(path, pngClaiming(40000, 30000));
  const QString e = formatError([&] { io::readMaskImage(path); });
  QVERIFY2(e.startsWith(QString::fromStdString(path.string())) && e.contains("40000x30000") && e.contains("beyond"), qPrintable(e));
  // 16-bit RGBA at 16384 x 16384: inside the pixel bound, but 2 GiB of samples.
  writeBytes(path, pngClaiming(16384, 16384, CV_16UC4));
  const QString e2 = formatError([&] { io::readImageFile(path, cv::IMREAD_UNCHANGED); });
  QVERIFY2(e2.contains("MiB to decode"), qPrintable(e2));
  // The same refusal for bytes in memory.
  const QString e3 = formatError([&] { io::decodeImageBytes(pngClaiming(40000, 30000), cv::IMREAD_GRAYSCALE, std::nullopt, "in memory"); });
  QVERIFY2(e3.startsWith("in memory: "), qPrintable(e3));
}

void TestImageIo::jpegHeaderBeyondBoundsRefused() {
  test::TempDir dir("jpg-huge");
  const auto path = dir.path() / "color_000000.jpg";
  // 40000 x 40000: past OpenCV's own bound its decoder asserts (a cv::Exception); at 1/2 it
  // made a 1.2 GB image of garbage.
  writeBytes(path, jpegClaiming(40000, 40000));
  QCOMPARE(io::probeImage(path).width, 40000);  // the probe reports what the header says
  for (int flags : {cv::IMREAD_COLOR, cv::IMREAD_REDUCED_COLOR_2}) {
    const QString e = formatError([&] { io::readImageFile(path, flags); });
    QVERIFY2(e.startsWith(QString::fromStdString(path.string())) && e.contains("40000x40000") && e.contains("beyond"), qPrintable(e));
  }
}

void TestImageIo::imageLargerThanItsCameraRefused() {
  test::TempDir dir("img-camera");
  const auto path = dir.path() / "depth_000000.png";
  io::writeDepthPng(path, cv::Mat(480, 640, CV_16UC1, cv::Scalar(500)));
  QCOMPARE(io::readDepthImage(path, cv::Size(640, 480)).size(), cv::Size(640, 480));
  QCOMPARE(io::readDepthImage(path, cv::Size(0, 0)).size(), cv::Size(640, 480));  // unknown: no limit
  const QString e = formatError([&] { io::readDepthImage(path, cv::Size(320, 240)); });
  QVERIFY2(e.contains("depth_000000.png") && e.contains("640x480 is larger than its camera's 320x240"), qPrintable(e));
}

// Headers that must neither be believed nor read past: every one a FormatError.
void TestImageIo::hostileHeaderBytesProbed() {
  const std::vector<std::vector<unsigned char>> hostile = {
      pngClaiming(0x80000000u, 16),  // beyond int: was probed as a negative width
      pngClaiming(0, 16),
      {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A},                          // signature only
      {0xFF, 0xD8, 0xFF, 0xD9},                                                // no frame header
      {0xFF, 0xD8, 0xFF, 0xC0, 0xFF, 0xFF, 0x08, 0x00, 0x10, 0xFF, 0xD9},      // segment past the end
      {0xFF, 0xD8, 0xFF, 0xC0, 0x00, 0x08, 0x08, 0x00, 0x10, 0x00, 0x10, 0x00, 0xFF, 0xD9},  // 0 components
  };
  for (std::size_t i = 0; i < hostile.size(); ++i) {
    const QString e = formatError([&] { io::probeImageBytes(hostile[i], "h"); });
    QVERIFY2(e.startsWith("h: "), qPrintable(QString::number(i) + ": " + e));
  }
  auto bad = pngClaiming(16, 16);
  bad[24] = 3;  // a bit depth PNG does not have
  QVERIFY(formatError([&] { io::probeImageBytes(bad, "h"); }).startsWith("h: "));
}

QTEST_GUILESS_MAIN(TestImageIo)
#include "test_image_io.moc"
