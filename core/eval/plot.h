#pragma once
// Small charts drawn with OpenCV for the `hocap eval --report DIR` page: error histograms per
// pipeline stage, error over time per object and hand, and a grid of overlay thumbnails of the
// worst frames. Images are CV_8UC3 BGR on a white background; text is FONT_HERSHEY_SIMPLEX and
// lines are antialiased. A colour left unset comes from a colour-blind-friendly palette
// (Okabe-Ito, see paletteColor).
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace hocap::eval {

// One line of a line chart. x empty means x = 0, 1, 2, ...; otherwise the first
// min(x.size(), y.size()) points are used, in the given order. A NaN (or infinite) y or x is a
// gap: the line stops before it and starts again after it; a point alone between gaps is a dot.
struct Series {
  std::string name;  // legend entry; a chart whose series all have no name has no legend
  std::vector<double> x, y;
  std::optional<cv::Scalar> color;  // BGR
};

struct ChartStyle {
  int width = 800;
  int height = 360;
  std::string title, xlabel, ylabel;
  std::optional<double> ymin, ymax;  // unset: from the data, widened to the nearest tick
};

// Where a chart put its data, so that callers (and tests) can find a value's pixel.
struct ChartGeometry {
  cv::Rect plot;    // the plot area inside the axes
  cv::Rect legend;  // the legend box (empty when there is none)
  double xmin = 0, xmax = 1, ymin = 0, ymax = 1;  // data values at the edges of the plot area
  bool hasData = false;
  cv::Point2d toPixel(double x, double y) const;  // image pixel of the data point (x, y)
};

// Line chart with axes, ticks with readable numbers (1-2-5 steps), grid, title and a legend at
// the right of the plot. Empty or all-NaN input gives a chart saying "no data".
cv::Mat lineChart(const std::vector<Series>& series, const ChartStyle& style, ChartGeometry* geometry = nullptr);

// Overlaid histograms (outlined steps over a light fill) of several groups on shared bins from 0
// to the 99th percentile of all their values; values above it are counted in the last bin (and
// values below 0 in the first), which the legend says. The legend, inside the plot at the top
// right, gives each group's n and mean (of all its finite values). NaN values are left out.
struct HistogramGroup {
  std::string name;
  std::vector<double> values;
  std::optional<cv::Scalar> color;  // BGR
};
cv::Mat histogramChart(const std::vector<HistogramGroup>& groups, int bins, const ChartStyle& style,
                       ChartGeometry* geometry = nullptr);

// Tiles resized to tileWidth (keeping their aspect) laid out in `columns` columns, row by row,
// each with its caption below ('\n' starts a new line; a line too long is cut with "...").
// Every cell is as high as the highest resized tile (smaller ones centred in it) plus the
// caption lines of the longest caption; cells are kThumbnailPadding apart and from the border:
// width = columns * (tileWidth + pad) + pad, height = rows * (cellHeight + captionHeight + pad) + pad.
// 1- and 4-channel tiles are converted to BGR, other depths scaled to 8 bit; an empty tile is a
// grey box. No tiles gives one empty cell saying "no images". Throws std::invalid_argument
// when columns or tileWidth is not positive.
constexpr int kThumbnailPadding = 8;
cv::Mat thumbnailGrid(const std::vector<cv::Mat>& tiles, const std::vector<std::string>& captions, int columns, int tileWidth);

// PNG written atomically (io::writeFileAtomic). Throws std::runtime_error (io::FormatError)
// naming the path when the image is empty, cannot be encoded or the file cannot be written.
void writePng(const std::filesystem::path& path, const cv::Mat& image);

// Fraction of pixels whose value differs from the most common one (0 for an empty image): the
// tests' check that a chart is not blank. 8-bit images of 1 to 4 channels (any type whose
// pixel fits in 8 bytes).
double nonBackgroundFraction(const cv::Mat& image);

// The default palette, BGR, cycling after 8 colours: series (or group) i with no colour of
// its own is drawn in paletteColor(i).
cv::Scalar paletteColor(std::size_t index);

// Tick values in [lo, hi]: the multiples of the smallest step of 1, 2 or 5 times 10^k that gives
// at most max(maxTicks, 2) of them; lo == hi gives {lo}, a non-finite end none.
std::vector<double> niceTicks(double lo, double hi, int maxTicks);

}  // namespace hocap::eval
