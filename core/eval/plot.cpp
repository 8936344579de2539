#include "eval/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <limits>
#include <span>
#include <stdexcept>
#include <unordered_map>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/atomic_write.h"
#include "io/format_error.h"

namespace hocap::eval {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTextScale = 0.42;
constexpr double kTitleScale = 0.6;
constexpr int kShift = 4;  // sub-pixel bits of the line coordinates
constexpr double kSub = 1 << kShift;
constexpr int kSwatch = 18;
constexpr int kLegendRow = 18;
const cv::Scalar kWhite(255, 255, 255), kText(40, 40, 40), kAxis(110, 110, 110), kGrid(228, 228, 228),
    kMuted(120, 120, 120);

cv::Size textSize(const std::string& s, double scale) {
  int baseline = 0;
  return cv::getTextSize(s, kFont, scale, 1, &baseline);
}

// Text placed by a point of its box: ax, ay = 0 left/top, 0.5 centre, 1 right/bottom.
void drawText(cv::Mat& img, const std::string& s, cv::Point at, double ax, double ay, double scale, const cv::Scalar& color) {
  const cv::Size sz = textSize(s, scale);
  const cv::Point org(at.x - static_cast<int>(ax * sz.width), at.y - static_cast<int>(ay * sz.height) + sz.height);
  cv::putText(img, s, org, kFont, scale, color, 1, cv::LINE_AA);
}

// Text turned a quarter anticlockwise, centred on `centre` (the y-axis label).
void drawVerticalText(cv::Mat& img, const std::string& s, cv::Point centre, double scale, const cv::Scalar& color) {
  const cv::Size sz = textSize(s, scale);
  cv::Mat tmp(sz.height * 2, sz.width + 4, CV_8UC3, kWhite);
  cv::putText(tmp, s, {2, sz.height + sz.height / 3}, kFont, scale, color, 1, cv::LINE_AA);
  cv::rotate(tmp, tmp, cv::ROTATE_90_COUNTERCLOCKWISE);
  const cv::Rect want(centre.x - tmp.cols / 2, centre.y - tmp.rows / 2, tmp.cols, tmp.rows);
  const cv::Rect r = want & cv::Rect(0, 0, img.cols, img.rows);
  if (r.empty()) return;
  cv::Mat roi = img(r);
  cv::min(roi, tmp(cv::Rect(r.x - want.x, r.y - want.y, r.width, r.height)), roi);  // dark text over white
}

std::string fitText(std::string s, double scale, int maxWidth) {
  if (textSize(s, scale).width <= maxWidth) return s;
  while (!s.empty() && textSize(s + "...", scale).width > maxWidth) s.pop_back();
  return s + "...";
}

std::string formatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

std::string formatTick(double v, double step) {
  if (std::abs(v) < step * 1e-6) v = 0;  // no "-0" or "1e-17"
  if (std::max(std::abs(v), step) >= 1e6 || step < 1e-4) return formatNumber(v);
  const int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// The smallest 1-2-5 step that splits `range` into at most `intervals` parts.
double niceStep(double range, int intervals) {
  const double rough = range / std::max(1, intervals);
  const double mag = std::pow(10.0, std::floor(std::log10(rough)));
  for (const double m : {1.0, 2.0, 5.0})
    if (m * mag >= rough * (1 - 1e-9)) return m * mag;
  return 10 * mag;
}

struct Axis {
  double lo, hi, step;
};
struct AxisSpec {
  double lo, hi;
  bool widenLo, widenHi;  // move that end out to the next tick
};

std::vector<double> ticksOf(const Axis& a) {
  std::vector<double> out;
  const double first = std::ceil(a.lo / a.step - 1e-9) * a.step;
  if (!std::isfinite(first) || !(a.step > 0)) return out;
  for (int k = 0; k < 100; ++k) {
    const double v = first + k * a.step;
    if (v > a.hi + a.step * 1e-9) break;
    out.push_back(std::abs(v) < a.step * 1e-9 ? 0.0 : v);
  }
  return out;
}

Axis makeAxis(AxisSpec s, int maxTicks) {
  double lo = s.lo, hi = s.hi;
  if (!(hi > lo)) {  // one value (or a bad fixed range): give it some room
    const double pad = lo != 0 ? std::abs(lo) * 0.1 : 1.0;
    if (s.widenLo == s.widenHi) lo -= pad, hi = lo + 2 * pad;
    else if (s.widenHi) hi = lo + 2 * pad;
    else lo = hi - 2 * pad;
  }
  double step = niceStep(hi - lo, std::max(1, maxTicks - 1));
  for (int tries = 0; tries < 32 && std::isfinite(step); ++tries, step = niceStep(step * 1.01, 1)) {  // widening adds ticks
    const double l = s.widenLo ? std::floor(lo / step + 1e-9) * step : lo, h = s.widenHi ? std::ceil(hi / step - 1e-9) * step : hi;
    if (ticksOf({l, h, step}).size() <= static_cast<std::size_t>(std::max(2, maxTicks))) return {l, h, step};
  }
  return {lo, hi, hi - lo};
}

cv::Mat blankChart(const ChartStyle& style) {
  if (style.width <= 0 || style.height <= 0) throw std::invalid_argument("chart size must be positive");
  return cv::Mat(style.height, style.width, CV_8UC3, kWhite);
}

int drawTitle(cv::Mat& img, const std::string& title) {  // returns the top of the plot
  if (title.empty()) return 14;
  const std::string t = fitText(title, kTitleScale, img.cols - 16);
  drawText(img, t, {img.cols / 2, 10}, 0.5, 0, kTitleScale, kText);
  return 10 + textSize(t, kTitleScale).height + 16;
}

cv::Mat noDataChart(const ChartStyle& style, ChartGeometry* geometry) {
  cv::Mat img = blankChart(style);
  const int top = drawTitle(img, style.title);
  const cv::Rect plot(10, top, std::max(1, img.cols - 20), std::max(1, img.rows - top - 10));
  cv::rectangle(img, plot, kGrid, 1);
  drawText(img, "no data", {plot.x + plot.width / 2, plot.y + plot.height / 2}, 0.5, 0.5, 0.8, kMuted);
  if (geometry) *geometry = ChartGeometry{plot, {}, 0, 1, 0, 1, false};
  return img;
}

// Title, axis labels, grid, ticks and frame; the plot area leaves legendWidth free at the right.
ChartGeometry drawFrame(cv::Mat& img, const ChartStyle& style, AxisSpec xs, AxisSpec ys, int legendWidth) {
  const int textH = textSize("0", kTextScale).height;
  const int top = drawTitle(img, style.title);
  const int bottom = 6 + textH + 10 + (style.xlabel.empty() ? 0 : textH + 10) + 6;
  const int plotH = std::max(10, img.rows - top - bottom);
  const Axis y = makeAxis(ys, std::clamp(plotH / 32 + 1, 3, 11));
  const std::vector<double> yTicks = ticksOf(y);
  int labelW = 0;
  for (const double t : yTicks) labelW = std::max(labelW, textSize(formatTick(t, y.step), kTextScale).width);
  const int left = 8 + (style.ylabel.empty() ? 0 : textH + 12) + labelW + 8;
  const int plotW = std::max(10, img.cols - left - (legendWidth > 0 ? legendWidth + 18 : 18));
  // As many x ticks as their labels leave room for.
  const double rough = niceStep(std::max(std::abs(xs.hi - xs.lo), 1e-12), 10);
  const int xLabelW = std::max(textSize(formatTick(xs.lo, rough), kTextScale).width, textSize(formatTick(xs.hi, rough), kTextScale).width);
  const Axis x = makeAxis(xs, std::clamp(plotW / (xLabelW + 24), 2, 11));

  ChartGeometry g{{left, top, plotW, plotH}, {}, x.lo, x.hi, y.lo, y.hi, true};
  const int right = left + plotW - 1, base = top + plotH - 1;
  for (const double t : yTicks) {
    const int py = cvRound(g.toPixel(x.lo, t).y);
    cv::line(img, {left, py}, {right, py}, kGrid, 1);
    cv::line(img, {left - 5, py}, {left - 1, py}, kAxis, 1);
    drawText(img, formatTick(t, y.step), {left - 8, py}, 1, 0.5, kTextScale, kText);
  }
  for (const double t : ticksOf(x)) {
    const int px = cvRound(g.toPixel(t, y.lo).x);
    cv::line(img, {px, top}, {px, base}, kGrid, 1);
    cv::line(img, {px, base + 1}, {px, base + 5}, kAxis, 1);
    drawText(img, formatTick(t, x.step), {px, base + 8}, 0.5, 0, kTextScale, kText);
  }
  cv::rectangle(img, g.plot, kAxis, 1);
  if (!style.xlabel.empty())
    drawText(img, fitText(style.xlabel, kTextScale, plotW), {left + plotW / 2, base + 8 + textH + 10}, 0.5, 0, kTextScale, kText);
  if (!style.ylabel.empty())
    drawVerticalText(img, fitText(style.ylabel, kTextScale, plotH), {8 + textH / 2 + 2, top + plotH / 2}, kTextScale, kText);
  return g;
}

// Liang-Barsky: the part of segment ab inside r, false when none.
bool clipSegment(cv::Point2d& a, cv::Point2d& b, const cv::Rect2d& r) {
  if (!std::isfinite(a.x) || !std::isfinite(a.y) || !std::isfinite(b.x) || !std::isfinite(b.y)) return false;
  const cv::Point2d d = b - a;
  const double p[4] = {-d.x, d.x, -d.y, d.y};
  const double q[4] = {a.x - r.x, r.x + r.width - a.x, a.y - r.y, r.y + r.height - a.y};
  double t0 = 0, t1 = 1;
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0) {
      if (q[i] < 0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0) t0 = std::max(t0, t);
    else t1 = std::min(t1, t);
    if (t0 > t1) return false;
  }
  const cv::Point2d a0 = a;
  a = a0 + t0 * d;
  b = a0 + t1 * d;
  return true;
}

cv::Point subPixel(const cv::Point2d& p) { return {cvRound(p.x * kSub), cvRound(p.y * kSub)}; }

cv::Rect2d innerPlot(const ChartGeometry& g) { return {double(g.plot.x), double(g.plot.y), g.plot.width - 1.0, g.plot.height - 1.0}; }

void drawSegment(cv::Mat& img, const ChartGeometry& g, cv::Point2d a, cv::Point2d b, const cv::Scalar& color) {
  if (clipSegment(a, b, innerPlot(g))) cv::line(img, subPixel(a), subPixel(b), color, 2, cv::LINE_AA, kShift);
}

struct LegendEntry {
  std::string text;
  cv::Scalar color;
  bool swatch = true;
};

int legendWidth(const std::vector<LegendEntry>& entries, int maxWidth) {
  if (entries.empty()) return 0;
  int w = 0;
  for (const auto& e : entries) w = std::max(w, textSize(e.text, kTextScale).width);
  return std::min(maxWidth, w + kSwatch + 20);
}

// Rows from the top of `area` (as many as fit, then "+N more"); a box blends out what is under it.
cv::Rect drawLegend(cv::Mat& img, const std::vector<LegendEntry>& entries, cv::Rect area, bool box) {
  if (entries.empty() || area.width <= 0) return {};
  const std::size_t fit = static_cast<std::size_t>(std::max(1, (area.height - 8) / kLegendRow));
  const std::size_t rows = std::min(entries.size(), fit);
  const cv::Rect r = cv::Rect(area.x, area.y, area.width, static_cast<int>(rows) * kLegendRow + 8) & cv::Rect(0, 0, img.cols, img.rows);
  if (r.empty()) return {};
  if (box) {
    cv::Mat roi = img(r);
    cv::addWeighted(roi, 0.15, cv::Mat(roi.size(), roi.type(), kWhite), 0.85, 0, roi);
    cv::rectangle(img, r, kGrid, 1);
  }
  for (std::size_t k = 0; k < rows; ++k) {
    const int y = r.y + 4 + static_cast<int>(k) * kLegendRow + kLegendRow / 2;
    const int textX = r.x + 6 + kSwatch + 6;
    const bool more = k + 1 == rows && entries.size() > rows;
    const LegendEntry& e = entries[k];
    if (e.swatch && !more) cv::line(img, {r.x + 6, y}, {r.x + 6 + kSwatch, y}, e.color, 3, cv::LINE_AA);
    const std::string text = more ? "+" + std::to_string(entries.size() - rows + 1) + " more" : e.text;
    drawText(img, fitText(text, kTextScale, r.x + r.width - textX - 4), {textX, y}, 0, 0.5, kTextScale, more ? kMuted : kText);
  }
  return r;
}

double percentile(std::vector<double> v, double q) {  // linear between order statistics
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(pos));
  if (i + 1 >= v.size()) return v.back();
  return v[i] + (pos - static_cast<double>(i)) * (v[i + 1] - v[i]);
}

}  // namespace

cv::Point2d ChartGeometry::toPixel(double x, double y) const {
  const double fx = (x - xmin) / (xmax - xmin), fy = (y - ymin) / (ymax - ymin);
  return {plot.x + fx * (plot.width - 1), plot.y + (1 - fy) * (plot.height - 1)};
}

cv::Scalar paletteColor(std::size_t index) {
  // Okabe-Ito: blue, vermillion, bluish green, reddish purple, orange, sky blue, black, yellow.
  static const cv::Scalar palette[] = {{178, 114, 0}, {0, 94, 213},   {115, 158, 0}, {167, 121, 204},
                                       {0, 159, 230}, {233, 180, 86}, {0, 0, 0},     {66, 228, 240}};
  return palette[index % std::size(palette)];
}

std::vector<double> niceTicks(double lo, double hi, int maxTicks) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {};
  if (hi < lo) std::swap(lo, hi);
  if (hi == lo) return {lo};
  return ticksOf({lo, hi, niceStep(hi - lo, std::max(2, maxTicks) - 1)});
}

cv::Mat lineChart(const std::vector<Series>& series, const ChartStyle& style, ChartGeometry* geometry) {
  const auto count = [](const Series& s) { return s.x.empty() ? s.y.size() : std::min(s.x.size(), s.y.size()); };
  const auto xAt = [](const Series& s, std::size_t i) { return s.x.empty() ? static_cast<double>(i) : s.x[i]; };
  const auto valid = [&](const Series& s, std::size_t i) { return i < count(s) && std::isfinite(xAt(s, i)) && std::isfinite(s.y[i]); };
  constexpr double inf = std::numeric_limits<double>::infinity();
  double xlo = inf, xhi = -inf, ylo = inf, yhi = -inf;
  std::vector<LegendEntry> legend;
  bool named = false;
  for (std::size_t k = 0; k < series.size(); ++k) {
    const Series& s = series[k];
    bool any = false;
    for (std::size_t i = 0; i < count(s); ++i)
      if (valid(s, i)) {
        any = true;
        xlo = std::min(xlo, xAt(s, i)), xhi = std::max(xhi, xAt(s, i));
        ylo = std::min(ylo, s.y[i]), yhi = std::max(yhi, s.y[i]);
      }
    named = named || !s.name.empty();
    legend.push_back({s.name + (any ? "" : " (no data)"), s.color.value_or(paletteColor(k))});
  }
  if (!(xlo <= xhi)) return noDataChart(style, geometry);
  if (!named) legend.clear();

  cv::Mat img = blankChart(style);
  const int legendW = legendWidth(legend, style.width * 3 / 10);
  ChartGeometry g = drawFrame(img, style, {xlo, xhi, false, false},
                              {style.ymin.value_or(ylo), style.ymax.value_or(yhi), !style.ymin, !style.ymax}, legendW);
  for (std::size_t k = 0; k < series.size(); ++k) {
    const Series& s = series[k];
    const cv::Scalar color = s.color.value_or(paletteColor(k));
    for (std::size_t i = 0; i < count(s); ++i) {
      if (!valid(s, i)) continue;
      const cv::Point2d p = g.toPixel(xAt(s, i), s.y[i]);
      if (i > 0 && valid(s, i - 1)) {
        drawSegment(img, g, g.toPixel(xAt(s, i - 1), s.y[i - 1]), p, color);
      } else if (!valid(s, i + 1) && innerPlot(g).contains(p)) {  // a point alone between gaps
        cv::circle(img, subPixel(p), 3 << kShift, color, cv::FILLED, cv::LINE_AA, kShift);
      }
    }
  }
  g.legend = drawLegend(img, legend, {g.plot.x + g.plot.width + 12, g.plot.y, legendW, g.plot.height}, false);
  if (geometry) *geometry = g;
  return img;
}

cv::Mat histogramChart(const std::vector<HistogramGroup>& groups, int bins, const ChartStyle& style, ChartGeometry* geometry) {
  if (bins < 1) throw std::invalid_argument("histogramChart: bins must be positive");
  std::vector<double> all;
  for (const auto& grp : groups)
    for (const double v : grp.values)
      if (std::isfinite(v)) all.push_back(v);
  if (all.empty()) return noDataChart(style, geometry);
  double hi = percentile(all, 0.99);
  if (!(hi > 0)) hi = std::max(1.0, *std::max_element(all.begin(), all.end()));
  const double binWidth = hi / bins;

  std::vector<std::vector<double>> counts(groups.size(), std::vector<double>(static_cast<std::size_t>(bins), 0.0));
  std::vector<LegendEntry> legend;
  std::size_t above = 0, below = 0;
  double maxCount = 0;
  for (std::size_t k = 0; k < groups.size(); ++k) {
    double sum = 0;
    std::size_t n = 0;
    for (const double v : groups[k].values) {
      if (!std::isfinite(v)) continue;
      above += v > hi, below += v < 0;
      const double b = std::clamp(std::floor(v / binWidth), 0.0, bins - 1.0);
      maxCount = std::max(maxCount, ++counts[k][static_cast<std::size_t>(b)]);
      sum += v, ++n;
    }
    const std::string name = groups[k].name.empty() ? "group " + std::to_string(k + 1) : groups[k].name;
    legend.push_back({name + "  n=" + std::to_string(n) + (n ? "  mean " + formatNumber(sum / static_cast<double>(n)) : ""),
                      groups[k].color.value_or(paletteColor(k))});
  }
  if (above) legend.push_back({std::to_string(above) + " values > " + formatNumber(hi) + " in the last bin", kMuted, false});
  if (below) legend.push_back({std::to_string(below) + " values < 0 in the first bin", kMuted, false});

  cv::Mat img = blankChart(style);
  ChartStyle st = style;
  if (st.ylabel.empty()) st.ylabel = "count";
  ChartGeometry g =
      drawFrame(img, st, {0, hi, false, false}, {style.ymin.value_or(0), style.ymax.value_or(maxCount), !style.ymin, !style.ymax}, 0);
  cv::Mat roi = img(g.plot);
  for (std::size_t k = 0; k < groups.size(); ++k) {  // light fills first, so that every outline shows
    cv::Mat fill = roi.clone();
    for (int b = 0; b < bins; ++b) {
      const double c = counts[k][static_cast<std::size_t>(b)];
      if (c <= 0) continue;
      const cv::Point2d p0 = g.toPixel(b * binWidth, std::max(g.ymin, 0.0)) - cv::Point2d(g.plot.tl());
      const cv::Point2d p1 = g.toPixel((b + 1) * binWidth, std::min(c, g.ymax)) - cv::Point2d(g.plot.tl());
      cv::rectangle(fill, cv::Point(cvRound(p0.x), cvRound(p0.y)), cv::Point(cvRound(p1.x), cvRound(p1.y)), legend[k].color, cv::FILLED);
    }
    cv::addWeighted(fill, 0.22, roi, 0.78, 0, roi);
  }
  for (std::size_t k = 0; k < groups.size(); ++k) {
    const auto& c = counts[k];
    std::vector<cv::Point2d> pts{g.toPixel(0, 0)};
    for (int b = 0; b < bins; ++b) {
      pts.push_back(g.toPixel(b * binWidth, c[static_cast<std::size_t>(b)]));
      pts.push_back(g.toPixel((b + 1) * binWidth, c[static_cast<std::size_t>(b)]));
    }
    pts.push_back(g.toPixel(hi, 0));
    for (std::size_t i = 1; i < pts.size(); ++i) drawSegment(img, g, pts[i - 1], pts[i], legend[k].color);
  }
  const int legendW = legendWidth(legend, g.plot.width * 6 / 10);
  g.legend = drawLegend(img, legend, {g.plot.x + g.plot.width - legendW - 6, g.plot.y + 6, legendW, g.plot.height - 12}, true);
  if (geometry) *geometry = g;
  return img;
}

cv::Mat thumbnailGrid(const std::vector<cv::Mat>& tiles, const std::vector<std::string>& captions, int columns, int tileWidth) {
  if (columns <= 0 || tileWidth <= 0) throw std::invalid_argument("thumbnailGrid: columns and tileWidth must be positive");
  constexpr int pad = kThumbnailPadding;
  std::vector<cv::Mat> scaled;
  int cellH = 0;
  for (const cv::Mat& t : tiles) {
    cv::Mat bgr;
    if (!t.empty()) {
      cv::Mat u8 = t;
      if (t.depth() != CV_8U) {
        double mn = 0, mx = 0;
        cv::minMaxLoc(t.clone().reshape(1), &mn, &mx);
        t.convertTo(u8, CV_8U, mx > mn ? 255 / (mx - mn) : 1, mx > mn ? -mn * 255 / (mx - mn) : 0);
      }
      if (u8.channels() == 2) cv::extractChannel(u8.clone(), u8, 0);
      if (u8.channels() == 3) bgr = u8;
      else cv::cvtColor(u8, bgr, u8.channels() == 4 ? cv::COLOR_BGRA2BGR : cv::COLOR_GRAY2BGR);
      const int h = std::max(1, static_cast<int>(std::lround(double(tileWidth) * bgr.rows / bgr.cols)));
      cv::resize(bgr, bgr, {tileWidth, h}, 0, 0, tileWidth < t.cols ? cv::INTER_AREA : cv::INTER_LINEAR);
      cellH = std::max(cellH, h);
    }
    scaled.push_back(bgr);
  }
  if (cellH == 0) cellH = std::max(1, tileWidth * 3 / 4);
  std::vector<std::vector<std::string>> lines(std::max(tiles.size(), std::size_t{1}));
  std::size_t maxLines = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    std::string text = tiles.empty() ? "no images" : i < captions.size() ? captions[i] : "";
    for (std::size_t start = 0; !text.empty() && start <= text.size();) {
      const std::size_t end = std::min(text.find('\n', start), text.size());
      lines[i].push_back(fitText(text.substr(start, end - start), kTextScale, tileWidth));
      start = end + 1;
    }
    maxLines = std::max(maxLines, lines[i].size());
  }
  const int lineH = textSize("Ag", kTextScale).height + 7;
  const int captionH = maxLines ? static_cast<int>(maxLines) * lineH + 4 : 0;
  const int n = static_cast<int>(lines.size()), cols = std::min(columns, n), rows = (n + cols - 1) / cols;
  cv::Mat out(rows * (cellH + captionH + pad) + pad, cols * (tileWidth + pad) + pad, CV_8UC3, kWhite);
  for (int i = 0; i < n; ++i) {
    const int x = pad + (i % cols) * (tileWidth + pad), y = pad + (i / cols) * (cellH + captionH + pad);
    const cv::Mat& t = i < static_cast<int>(scaled.size()) ? scaled[static_cast<std::size_t>(i)] : cv::Mat();
    if (t.empty()) {
      cv::rectangle(out, cv::Rect(x, y, tileWidth, cellH), cv::Scalar(235, 235, 235), cv::FILLED);
    } else {
      const int h = std::min(t.rows, cellH);
      t.rowRange(0, h).copyTo(out(cv::Rect(x, y + (cellH - h) / 2, tileWidth, h)));
    }
    for (std::size_t l = 0; l < lines[static_cast<std::size_t>(i)].size(); ++l)
      drawText(out, lines[static_cast<std::size_t>(i)][l], {x, y + cellH + 4 + static_cast<int>(l) * lineH}, 0, 0, kTextScale, kText);
  }
  return out;
}

void writePng(const std::filesystem::path& path, const cv::Mat& image) {
  if (image.empty()) throw io::FormatError(path, "cannot write an empty image as PNG");
  std::vector<uchar> buf;
  try {
    if (!cv::imencode(".png", image, buf)) throw io::FormatError(path, "PNG encoding failed");
  } catch (const cv::Exception& e) {
    throw io::FormatError(path, std::string("PNG encoding failed: ") + e.what());
  }
  io::writeFileAtomic(path, std::as_bytes(std::span<const uchar>(buf)));
}

double nonBackgroundFraction(const cv::Mat& image) {
  if (image.empty()) return 0.0;
  const std::size_t es = image.elemSize();
  if (es > sizeof(std::uint64_t)) throw std::invalid_argument("nonBackgroundFraction: pixels of more than 8 bytes");
  std::unordered_map<std::uint64_t, std::size_t> counts;
  for (int r = 0; r < image.rows; ++r) {
    const uchar* row = image.ptr(r);
    for (int c = 0; c < image.cols; ++c) {
      std::uint64_t key = 0;
      std::memcpy(&key, row + static_cast<std::size_t>(c) * es, es);
      ++counts[key];
    }
  }
  std::size_t most = 0;
  for (const auto& [key, n] : counts) most = std::max(most, n);
  return 1.0 - static_cast<double>(most) / static_cast<double>(image.total());
}

}  // namespace hocap::eval
