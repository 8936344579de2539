// The report's charts, checked by their pixels: a series' colour lies where its data are
// (through ChartGeometry::toPixel), a NaN leaves a gap, histogram outlines stand at the heights
// of the counts, "no data" charts are not blank, the thumbnail grid has the size of its layout,
// and a PNG read back equals what was written.
#include <QTemporaryDir>
#include <QtTest>

#include <cmath>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "eval/plot.h"

using namespace hocap;
using eval::ChartGeometry;
using eval::ChartStyle;
using eval::HistogramGroup;
using eval::Series;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const cv::Scalar kRed(0, 0, 230), kBlue(200, 80, 0), kGreen(0, 160, 0);

bool isColor(const cv::Vec3b& p, const cv::Scalar& c, double tol = 60) {
  return std::abs(p[0] - c[0]) + std::abs(p[1] - c[1]) + std::abs(p[2] - c[2]) <= tol;
}

// A pixel of the colour within `radius` of p.
bool colorNear(const cv::Mat& img, cv::Point2d p, const cv::Scalar& c, int radius) {
  const int cx = cvRound(p.x), cy = cvRound(p.y);
  for (int y = cy - radius; y <= cy + radius; ++y)
    for (int x = cx - radius; x <= cx + radius; ++x)
      if (x >= 0 && y >= 0 && x < img.cols && y < img.rows && isColor(img.at<cv::Vec3b>(y, x), c)) return true;
  return false;
}

// The topmost pixel of the colour in column x inside the plot, outside the legend; -1 if none.
int topOfColor(const cv::Mat& img, const ChartGeometry& g, int x, const cv::Scalar& c) {
  for (int y = g.plot.y; y < g.plot.y + g.plot.height; ++y)
    if (!g.legend.contains({x, y}) && isColor(img.at<cv::Vec3b>(y, x), c)) return y;
  return -1;
}

std::vector<double> range(int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(i);
  return v;
}

}  // namespace

class TestPlot : public QObject {
  Q_OBJECT
 private slots:
  void niceTicksUseOneTwoFiveSteps();
  void chartsHaveTheSizeOfTheirStyle();
  void risingLineIsDrawnWhereItsDataAre();
  void nanLeavesAGapAndALonePointIsADot();
  void histogramOutlinesStandAtTheCounts();
  void valuesAboveThe99thPercentileGoInTheLastBin();
  void noDataChartsAreNotBlank();
  void thumbnailGridHasTheSizeOfItsLayout();
  void writePngRoundTrips();
  void writePngFailureNamesThePath();
  void nonBackgroundFraction();
};

void TestPlot::niceTicksUseOneTwoFiveSteps() {
  QCOMPARE(eval::niceTicks(0, 17, 6), (std::vector<double>{0, 5, 10, 15}));
  QCOMPARE(eval::niceTicks(-1, 1, 5), (std::vector<double>{-1, -0.5, 0, 0.5, 1}));
  QCOMPARE(eval::niceTicks(3, 3, 5), std::vector<double>{3});
  for (const auto& [lo, hi] : std::vector<std::pair<double, double>>{{0, 1}, {0.013, 0.91}, {-37, 1234}, {1e5, 3e6}, {2.5, 2.6}}) {
    const auto t = eval::niceTicks(lo, hi, 8);
    QVERIFY2(t.size() >= 2 && t.size() <= 8, qPrintable(QString("%1..%2: %3 ticks").arg(lo).arg(hi).arg(t.size())));
    const double step = t[1] - t[0], mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
    const bool oneTwoFive = std::abs(mantissa - 1) < 1e-6 || std::abs(mantissa - 2) < 1e-6 || std::abs(mantissa - 5) < 1e-6;
    QVERIFY2(oneTwoFive, qPrintable(QString::number(step)));
    QVERIFY(t.front() >= lo - 1e-9 * step && t.back() <= hi + 1e-9 * step);
  }
}

void TestPlot::chartsHaveTheSizeOfTheirStyle() {
  ChartStyle style;
  const cv::Mat def = eval::lineChart({{"a", {}, {1, 2, 3}, {}}}, style);
  QCOMPARE(def.cols, 800);
  QCOMPARE(def.rows, 360);
  QCOMPARE(def.type(), CV_8UC3);
  style.width = 640;
  style.height = 300;
  style.title = "title";
  style.xlabel = "frame";
  style.ylabel = "mm";
  for (const cv::Mat& m : {eval::lineChart({{"a", {}, {1, 2, 3}, {}}}, style), eval::histogramChart({{"g", {1, 2, 3}, {}}}, 10, style),
                           eval::lineChart({}, style), eval::histogramChart({}, 10, style)}) {
    QCOMPARE(m.cols, 640);
    QCOMPARE(m.rows, 300);
    QCOMPARE(m.type(), CV_8UC3);
  }
  style.width = 0;
  QVERIFY_THROWS_EXCEPTION(std::invalid_argument, eval::lineChart({}, style));
}

void TestPlot::risingLineIsDrawnWhereItsDataAre() {
  Series s{"rising", range(101), range(101), kRed};
  ChartStyle style;
  style.title = "rising";
  ChartGeometry g;
  const cv::Mat img = eval::lineChart({s}, style, &g);
  QVERIFY(g.hasData);
  QVERIFY(g.xmin <= 0 && g.xmax >= 100 && g.ymin <= 0 && g.ymax >= 100);
  QVERIFY(!g.legend.empty());
  QVERIFY(g.legend.x >= g.plot.x + g.plot.width);  // the legend is at the right of the plot

  double leftY = 0, rightY = 0;
  int left = 0, right = 0, outside = 0;
  const cv::Rect plot(g.plot.x - 2, g.plot.y - 2, g.plot.width + 4, g.plot.height + 4);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      if (!isColor(img.at<cv::Vec3b>(y, x), kRed)) continue;
      if (!plot.contains({x, y})) {
        outside += !g.legend.contains({x, y});
        continue;
      }
      if (x < g.plot.x + g.plot.width / 4) leftY += y, ++left;
      if (x > g.plot.x + 3 * g.plot.width / 4) rightY += y, ++right;
    }
  QCOMPARE(outside, 0);
  QVERIFY2(left > 50 && right > 50, qPrintable(QString("%1 %2").arg(left).arg(right)));
  leftY /= left, rightY /= right;
  QVERIFY2(leftY > rightY + g.plot.height / 3.0, qPrintable(QString("left %1 right %2").arg(leftY).arg(rightY)));
  for (const double v : {10.0, 50.0, 90.0}) QVERIFY2(colorNear(img, g.toPixel(v, v), kRed, 1), qPrintable(QString::number(v)));
  QVERIFY(!colorNear(img, g.toPixel(10, 90), kRed, 3));
  QVERIFY(!colorNear(img, g.toPixel(90, 10), kRed, 3));

  // Without a colour of its own, the first series is drawn in the first palette colour.
  s.color.reset();
  const cv::Mat dflt = eval::lineChart({s}, style, &g);
  QVERIFY(colorNear(dflt, g.toPixel(50, 50), eval::paletteColor(0), 1));
  QVERIFY(eval::paletteColor(0) != eval::paletteColor(1));
}

void TestPlot::nanLeavesAGapAndALonePointIsADot() {
  std::vector<double> flat(101, 5.0), lone(101, kNaN);
  for (int i = 40; i <= 60; ++i) flat[static_cast<std::size_t>(i)] = kNaN;
  lone[30] = 8;
  ChartStyle style;
  style.ymin = 0;
  style.ymax = 10;
  ChartGeometry g;
  const cv::Mat img = eval::lineChart({{"flat", range(101), flat, kRed}, {"lone", range(101), lone, kBlue}}, style, &g);
  QCOMPARE(g.ymin, 0.0);
  QCOMPARE(g.ymax, 10.0);
  for (const double x : {20.0, 38.0, 62.0, 80.0}) QVERIFY2(colorNear(img, g.toPixel(x, 5), kRed, 1), qPrintable(QString::number(x)));
  for (const double x : {43.0, 50.0, 57.0}) QVERIFY2(!colorNear(img, g.toPixel(x, 5), kRed, 4), qPrintable(QString::number(x)));
  QVERIFY(colorNear(img, g.toPixel(30, 8), kBlue, 1));
  const cv::Point2d dot = g.toPixel(30, 8);
  QVERIFY(!colorNear(img, dot + cv::Point2d(12, 0), kBlue, 2));
  QVERIFY(!colorNear(img, dot - cv::Point2d(12, 0), kBlue, 2));
}

void TestPlot::histogramOutlinesStandAtTheCounts() {
  // A: 40, 20, 10, 5 values in four bins; B the other way round. The 99th percentile is 3.5, so
  // the bins are [0, 0.875), [0.875, 1.75), ...; 3.5 itself goes in the last one.
  HistogramGroup a{"A", {}, kBlue}, b{"B", {}, kGreen};
  const int countsA[4] = {40, 20, 10, 5}, countsB[4] = {5, 10, 20, 30};
  for (int bin = 0; bin < 4; ++bin) {
    for (int i = 0; i < countsA[bin]; ++i) a.values.push_back(bin + 0.5);
    for (int i = 0; i < countsB[bin]; ++i) b.values.push_back(bin + 0.5);
  }
  b.values.push_back(kNaN);  // left out
  ChartStyle style;
  style.height = 420;
  style.ymax = 100;  // the bars in the lower part, the legend above them
  ChartGeometry g;
  const cv::Mat img = eval::histogramChart({a, b}, 4, style, &g);
  QCOMPARE(g.xmin, 0.0);
  QVERIFY2(std::abs(g.xmax - 3.5) < 1e-9, qPrintable(QString::number(g.xmax)));
  QCOMPARE(g.ymin, 0.0);
  QCOMPARE(g.ymax, 100.0);
  QVERIFY(!g.legend.empty() && (g.legend & g.plot) == g.legend);  // inside the plot

  const double binWidth = 3.5 / 4;
  int topA[4], topB[4];
  for (int bin = 0; bin < 4; ++bin) {
    const int x = cvRound(g.toPixel((bin + 0.5) * binWidth, 0).x);
    topA[bin] = topOfColor(img, g, x, kBlue);
    topB[bin] = topOfColor(img, g, x, kGreen);
    const double wantA = g.toPixel(0, countsA[bin]).y, wantB = g.toPixel(0, countsB[bin]).y;
    QVERIFY2(std::abs(topA[bin] - wantA) <= 2.5, qPrintable(QString("A bin %1: top %2, want %3").arg(bin).arg(topA[bin]).arg(wantA)));
    QVERIFY2(std::abs(topB[bin] - wantB) <= 2.5, qPrintable(QString("B bin %1: top %2, want %3").arg(bin).arg(topB[bin]).arg(wantB)));
  }
  for (int bin = 1; bin < 4; ++bin) {
    QVERIFY(topA[bin] > topA[bin - 1]);  // A falls: lower in the image from bin to bin
    QVERIFY(topB[bin] < topB[bin - 1]);  // B rises
  }
  // Under A's outline of bin 0, above B's, a light tint of A's colour.
  const cv::Vec3b tint = img.at<cv::Vec3b>(cvRound(g.toPixel(0, 25).y), cvRound(g.toPixel(0.5 * binWidth, 0).x));
  QVERIFY2(tint[0] > tint[2] + 20 && tint[1] >= 150 && tint[2] >= 150 && tint != cv::Vec3b(255, 255, 255),
           qPrintable(QString("%1 %2 %3").arg(tint[0]).arg(tint[1]).arg(tint[2])));
  const double base = g.toPixel(0, 0).y;
  QVERIFY(std::abs((base - topA[0]) / (base - topA[1]) - 2.0) < 0.15);  // 40 against 20
}

void TestPlot::valuesAboveThe99thPercentileGoInTheLastBin() {
  HistogramGroup g1{"errors", {}, kRed};
  for (int i = 0; i < 1000; ++i) g1.values.push_back(i);
  for (int i = 0; i < 5; ++i) g1.values.push_back(1e6);
  ChartStyle style;
  style.height = 500;
  style.ymax = 200;  // the bars below the legend
  ChartGeometry g;
  const cv::Mat img = eval::histogramChart({g1}, 10, style, &g);
  QVERIFY2(g.xmax > 990 && g.xmax < 1000, qPrintable(QString::number(g.xmax)));
  // ~100 values a bin; the last also holds the 10 above the percentile.
  const double binWidth = g.xmax / 10;
  const auto top = [&](int bin) { return topOfColor(img, g, cvRound(g.toPixel((bin + 0.5) * binWidth, 0).x), kRed); };
  const double tenCounts = g.toPixel(0, 0).y - g.toPixel(0, 10).y;
  QVERIFY(top(9) > g.legend.y + g.legend.height);
  for (int bin = 1; bin < 8; ++bin) {
    QVERIFY2(std::abs(top(bin) - g.toPixel(0, 100).y) < tenCounts / 3, qPrintable(QString("bin %1").arg(bin)));
    QVERIFY2(top(9) < top(bin) - tenCounts / 2, qPrintable(QString("bin %1").arg(bin)));
  }
}

void TestPlot::noDataChartsAreNotBlank() {
  ChartStyle style;
  style.title = "nothing";
  ChartGeometry g;
  const std::vector<cv::Mat> charts{
      eval::lineChart({}, style, &g), eval::lineChart({{"gaps", {}, {kNaN, kNaN}, {}}, {"empty", {}, {}, {}}}, style),
      eval::histogramChart({}, 20, style), eval::histogramChart({{"nan", {kNaN}, {}}, {"empty", {}, {}}}, 20, style)};
  QVERIFY(!g.hasData);
  for (const cv::Mat& m : charts) {
    const double f = eval::nonBackgroundFraction(m);
    QVERIFY2(f > 0.002 && f < 0.5, qPrintable(QString::number(f)));
  }
  // Not just a title: the same chart without one still shows something.
  QVERIFY(eval::nonBackgroundFraction(eval::lineChart({}, ChartStyle{})) > 0.002);
}

void TestPlot::thumbnailGridHasTheSizeOfItsLayout() {
  constexpr int pad = eval::kThumbnailPadding;
  std::vector<cv::Mat> tiles;
  for (int i = 0; i < 5; ++i) tiles.emplace_back(480, 640, CV_8UC3, cv::Scalar(40.0 * i, 100, 50));
  const cv::Mat bare = eval::thumbnailGrid(tiles, {}, 3, 160);  // 160x120 tiles, 3 + 2
  QCOMPARE(bare.cols, 3 * (160 + pad) + pad);
  QCOMPARE(bare.rows, 2 * (120 + pad) + pad);
  // Tile 4 (row 1, column 1) is where the layout puts it; the cell after it is background.
  QCOMPARE(bare.at<cv::Vec3b>(pad + 128 + 60, pad + 168 + 80), cv::Vec3b(160, 100, 50));
  QCOMPARE(bare.at<cv::Vec3b>(pad + 128 + 60, pad + 2 * 168 + 80), cv::Vec3b(255, 255, 255));

  const cv::Mat captioned = eval::thumbnailGrid(tiles, {"frame 1", "frame 2", "frame 3", "frame 4", "frame 5"}, 3, 160);
  QCOMPARE(captioned.cols, bare.cols);
  const int captionH = (captioned.rows - bare.rows) / 2;
  QVERIFY2(captionH >= 10 && captionH <= 30, qPrintable(QString::number(captionH)));
  const cv::Mat under = captioned(cv::Rect(pad, pad + 120, 160, captionH));  // the first caption
  QVERIFY(eval::nonBackgroundFraction(under) > 0.02);
  const cv::Mat twoLines = eval::thumbnailGrid(tiles, {"frame 1\nADD-S 4.2 mm"}, 3, 160);
  QVERIFY(twoLines.rows > captioned.rows);

  // A square grey tile makes every cell 160 high; fewer tiles than columns, fewer columns.
  const cv::Mat mixed = eval::thumbnailGrid({tiles[0], cv::Mat(100, 100, CV_8UC1, cv::Scalar(7))}, {}, 4, 160);
  QCOMPARE(mixed.cols, 2 * (160 + pad) + pad);
  QCOMPARE(mixed.rows, 160 + 2 * pad);
  QCOMPARE(mixed.type(), CV_8UC3);
  QCOMPARE(mixed.at<cv::Vec3b>(pad + 80, pad + 168 + 80), cv::Vec3b(7, 7, 7));
  QVERIFY(eval::nonBackgroundFraction(eval::thumbnailGrid({}, {}, 3, 160)) > 0);
  QVERIFY_THROWS_EXCEPTION(std::invalid_argument, eval::thumbnailGrid(tiles, {}, 0, 160));
}

void TestPlot::writePngRoundTrips() {
  QTemporaryDir dir;
  QVERIFY(dir.isValid());
  const std::filesystem::path path = std::filesystem::path(dir.path().toStdString()) / "report" / "hist.png";
  const cv::Mat chart = eval::histogramChart({{"a", {1, 2, 2, 3, 3, 3}, {}}}, 5, ChartStyle{});
  eval::writePng(path, chart);
  const cv::Mat back = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  QCOMPARE(back.size(), chart.size());
  QCOMPARE(back.type(), chart.type());
  QCOMPARE(cv::norm(back, chart, cv::NORM_INF), 0.0);
  eval::writePng(path, eval::lineChart({}, ChartStyle{}));  // over the old one
  QCOMPARE(cv::imread(path.string()).size(), cv::Size(800, 360));
  const auto files = std::distance(std::filesystem::directory_iterator(path.parent_path()), std::filesystem::directory_iterator());
  QCOMPARE(files, std::ptrdiff_t{1});  // no temporary left beside it
}

void TestPlot::writePngFailureNamesThePath() {
  QTemporaryDir dir;
  const std::filesystem::path file = std::filesystem::path(dir.path().toStdString()) / "plain-file";
  std::ofstream(file) << "x";
  const auto messageOf = [](const std::filesystem::path& p, const cv::Mat& image) -> std::string {
    try {
      eval::writePng(p, image);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return {};
  };
  const std::filesystem::path under = file / "sub" / "chart.png";  // a folder that cannot be made
  QVERIFY(messageOf(under, cv::Mat(10, 10, CV_8UC3, cv::Scalar::all(0))).find(under.string()) != std::string::npos);
  const std::filesystem::path empty = file.parent_path() / "empty.png";
  QVERIFY(messageOf(empty, cv::Mat()).find(empty.string()) != std::string::npos);
  QVERIFY(!std::filesystem::exists(empty));
}

void TestPlot::nonBackgroundFraction() {
  cv::Mat blank(100, 100, CV_8UC3, cv::Scalar(255, 255, 255));
  QCOMPARE(eval::nonBackgroundFraction(blank), 0.0);
  QCOMPARE(eval::nonBackgroundFraction(cv::Mat()), 0.0);
  cv::rectangle(blank, cv::Rect(0, 0, 10, 10), cv::Scalar(0, 0, 0), cv::FILLED);
  QCOMPARE(eval::nonBackgroundFraction(blank), 0.01);
  cv::Mat gray(10, 10, CV_8UC1, cv::Scalar(3));  // the most common value need not be white
  gray.row(0).setTo(200);
  QCOMPARE(eval::nonBackgroundFraction(gray), 0.1);
}

QTEST_GUILESS_MAIN(TestPlot)
#include "test_plot.moc"
