// COCO RLE as pycocotools writes it: runs down each column from a run of zeros, the compressed
// string's 5-bit characters with runs relative to the one two before (negative differences
// included); decoding gives the mask back; and the tight boxes BOP and COCO use.
#include <QtTest>

#include <random>

#include "export/coco_rle.h"
#include "export/mask_stats.h"

using namespace hocap::exporting;

class TestCocoRle : public QObject {
  Q_OBJECT
 private slots:
  void runsAreColumnMajorFromZeros();
  void compressedStringMatchesPycocotools();
  void randomMasksRoundTrip();
  void boxesAreTightAndInside();
};

void TestCocoRle::runsAreColumnMajorFromZeros() {
  // 3 rows x 2 columns; column 0 = (1, 1, 0), column 1 = (0, 1, 1).
  cv::Mat m = (cv::Mat_<std::uint8_t>(3, 2) << 1, 0, 1, 1, 0, 1);
  const auto rle = encodeRle(m);
  QCOMPARE(rle.height, 3);
  QCOMPARE(rle.width, 2);
  QCOMPARE(rle.counts, (std::vector<std::uint32_t>{0, 2, 2, 2}));
  QCOMPARE(rleArea(rle), std::uint64_t{4});
  QCOMPARE(cv::countNonZero(decodeRle(rle) != m), 0);  // 0/1 like m
  QCOMPARE(encodeRle(cv::Mat::zeros(4, 5, CV_8UC1)).counts, (std::vector<std::uint32_t>{20}));
}

void TestCocoRle::compressedStringMatchesPycocotools() {
  // Worked by hand from pycocotools' rleToString: 2 -> '2'; 30 -> 'n0' (bit 4 set: a second
  // character); 3 -> '3'; 1 - 30 = -29 -> 'SO'.
  QCOMPARE(QString::fromStdString(compressRleCounts({2, 30, 3, 1})), QString("2n03SO"));
  QCOMPARE(decompressRleCounts("2n03SO"), (std::vector<std::uint32_t>{2, 30, 3, 1}));
  QCOMPARE(QString::fromStdString(compressRleCounts({0, 5, 4})), QString("054"));
  QVERIFY_THROWS_EXCEPTION(std::invalid_argument, decompressRleCounts("n"));  // ends inside a run
}

void TestCocoRle::randomMasksRoundTrip() {
  std::mt19937 rng(7);
  for (int t = 0; t < 50; ++t) {
    const int h = 1 + static_cast<int>(rng() % 60), w = 1 + static_cast<int>(rng() % 80);
    cv::Mat m(h, w, CV_8UC1, cv::Scalar(0));
    // Blobs (long runs) and noise (short ones), so that differences go both ways.
    for (int b = 0; b < 3; ++b)
      m(cv::Rect(static_cast<int>(rng() % w), static_cast<int>(rng() % h), 1 + static_cast<int>(rng() % w), 1 + static_cast<int>(rng() % h)) &
        cv::Rect(0, 0, w, h))
          .setTo(1);
    for (int n = 0; n < h * w / 10; ++n) m.at<std::uint8_t>(static_cast<int>(rng() % h), static_cast<int>(rng() % w)) ^= 1;
    auto rle = encodeRle(m);
    rle.counts = decompressRleCounts(compressRleCounts(rle.counts));
    QCOMPARE(cv::countNonZero(decodeRle(rle) != m), 0);
    QCOMPARE(rleArea(rle), static_cast<std::uint64_t>(cv::countNonZero(m)));
  }
}

void TestCocoRle::boxesAreTightAndInside() {
  cv::Mat labels(10, 12, CV_8UC1, cv::Scalar(0));
  labels(cv::Rect(0, 2, 3, 4)).setTo(1);
  labels(cv::Rect(11, 9, 1, 1)).setTo(5);
  const auto s = labelStats(labels);
  QCOMPARE(s[1].box(), (std::array<int, 4>{0, 2, 3, 4}));
  QCOMPARE(s[1].count, 12L);
  QCOMPARE(s[5].box(), (std::array<int, 4>{11, 9, 1, 1}));
  QCOMPARE(s[2].box(), (std::array<int, 4>{-1, -1, -1, -1}));
  QCOMPARE(maskStats(labels == 1).box(), s[1].box());
}

QTEST_GUILESS_MAIN(TestCocoRle)
#include "test_coco_rle.moc"
