// Frame images: probe sizes without decoding, refuse truncated files, depth stays 16-bit mm.
#include <QtTest>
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
};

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

QTEST_GUILESS_MAIN(TestImageIo)
#include "test_image_io.moc"
