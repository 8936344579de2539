#include "sync_offset_plot.h"

#include <QPainter>
#include <QPainterPath>
#include <cmath>

namespace hocap::views {

SyncOffsetPlot::SyncOffsetPlot(QWidget* parent) : QWidget(parent) {
  setMinimumHeight(140);
  setObjectName(QStringLiteral("syncOffsetPlot"));
}

void SyncOffsetPlot::setOffsets(QStringList names, std::vector<std::vector<double>> offsets, double toleranceMs) {
  names_ = std::move(names);
  offsets_ = std::move(offsets);
  tolerance_ = toleranceMs;
  update();
}

int SyncOffsetPlot::gapCount() const {
  int n = 0;
  for (const auto& s : offsets_)
    for (double v : s) n += std::isnan(v);
  return n;
}

void SyncOffsetPlot::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.setRenderHint(QPainter::Antialiasing);
  p.fillRect(rect(), palette().base());
  const QRectF plot = QRectF(rect()).adjusted(48, 18, -12, -22);
  p.setPen(palette().text().color());
  p.drawText(QRectF(plot.left(), 0, plot.width(), 16), Qt::AlignLeft | Qt::AlignVCenter,
             QStringLiteral("stamp minus the master's, ms, per frame (%1 streams; dashed: the tolerance, %2 ms)")
                 .arg(offsets_.size())
                 .arg(tolerance_, 0, 'f', 1));
  std::size_t frames = 0;
  double extent = tolerance_;
  for (const auto& s : offsets_) {
    frames = std::max(frames, s.size());
    for (double v : s)
      if (!std::isnan(v) && std::abs(v) <= 4 * std::max(tolerance_, 1.0)) extent = std::max(extent, std::abs(v));  // the PV can sit farther out
  }
  if (frames == 0 || extent <= 0) return;
  extent *= 1.1;
  auto x = [&](double f) { return plot.left() + plot.width() * (frames > 1 ? f / static_cast<double>(frames - 1) : 0.5); };
  auto y = [&](double ms) { return plot.center().y() - plot.height() / 2 * std::clamp(ms / extent, -1.0, 1.0); };
  // Axes, zero and the tolerance.
  p.setPen(QPen(palette().mid().color(), 1));
  p.drawRect(plot);
  p.drawLine(QPointF(plot.left(), y(0)), QPointF(plot.right(), y(0)));
  p.setPen(QPen(QColor(200, 120, 40), 1, Qt::DashLine));
  for (double t : {tolerance_, -tolerance_}) p.drawLine(QPointF(plot.left(), y(t)), QPointF(plot.right(), y(t)));
  p.setPen(palette().text().color());
  for (double t : {extent / 1.1, 0.0, -extent / 1.1})
    p.drawText(QRectF(0, y(t) - 8, 44, 16), Qt::AlignRight | Qt::AlignVCenter, QString::number(t, 'f', 1));
  p.drawText(QRectF(plot.left(), plot.bottom() + 2, 60, 18), Qt::AlignLeft, QStringLiteral("0"));
  p.drawText(QRectF(plot.right() - 60, plot.bottom() + 2, 60, 18), Qt::AlignRight, QString::number(frames - 1));
  // One line per stream, a hue per stream; gaps break the line and get a red tick.
  for (std::size_t k = 0; k < offsets_.size(); ++k) {
    QColor c = QColor::fromHsv(static_cast<int>(300 * k / std::max<std::size_t>(1, offsets_.size())), 200, 200);
    c.setAlpha(170);
    p.setPen(QPen(c, 1.2));
    QPainterPath path;
    bool open = false;
    for (std::size_t f = 0; f < offsets_[k].size(); ++f) {
      const double v = offsets_[k][f];
      if (std::isnan(v)) {
        open = false;
        continue;
      }
      const QPointF pt(x(static_cast<double>(f)), y(v));
      if (open) path.lineTo(pt);
      else path.moveTo(pt), open = true;
    }
    p.drawPath(path);
  }
  p.setPen(QPen(QColor(210, 40, 30), 2));
  for (const auto& s : offsets_)
    for (std::size_t f = 0; f < s.size(); ++f)
      if (std::isnan(s[f])) p.drawLine(QPointF(x(static_cast<double>(f)), plot.bottom()), QPointF(x(static_cast<double>(f)), plot.bottom() - 8));
}

}  // namespace hocap::views
