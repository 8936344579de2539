#pragma once
// The timeline's painted part: ruler with the cursor, the strip rows (label column on the left),
// legend. The heat strips are cached images (one column per frame, or per screen pixel holding
// the worst frame of its bucket, so no bad frame disappears when zoomed out); paintEvent only
// scales them. Used by Timeline (timeline.h) alone, which wires its callbacks.
#include <QHBoxLayout>
#include <QHelpEvent>
#include <QImage>
#include <QKeyEvent>
#include <QLabel>
#include <QMouseEvent>
#include <QPainter>
#include <QScrollBar>
#include <QSignalBlocker>
#include <QSpinBox>
#include <QStyle>
#include <QToolButton>
#include <QToolTip>
#include <QVBoxLayout>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>
#include <functional>

#include "review/quality_tracks.h"

namespace hocap::views {
namespace timeline_style {

inline constexpr int kRulerHeight = 22;
inline constexpr int kRowHeight = 14;
inline constexpr int kRowPitch = 16;
inline constexpr int kLegendHeight = 18;
inline constexpr int kRightMargin = 8;
inline constexpr int kPreferredRows = 8;
inline constexpr int kCompareHeight = 5;  // the "before" strip under a track, while comparing
inline const QColor kSelection(20, 90, 220);

// Good (0) green, through yellow, to bad (1) red.
inline QRgb heatColour(float badness) {
  const float b = std::clamp(badness, 0.f, 1.f);
  const auto lerp = [](int a, int c, float t) { return static_cast<int>(std::lround(static_cast<float>(a) + static_cast<float>(c - a) * t)); };
  if (b < 0.5f) {
    const float t = b * 2;
    return qRgb(lerp(46, 245, t), lerp(170, 205, t), lerp(80, 50, t));
  }
  const float t = (b - 0.5f) * 2;
  return qRgb(lerp(245, 215, t), lerp(205, 40, t), lerp(50, 40, t));
}

inline QString trackLabel(const review::QualityTrack& t) {
  const QString dot = QStringLiteral(" \u00b7 ");
  return QString::fromStdString(t.stage) + dot + QString::fromStdString(t.subject) + dot + QString::fromStdString(t.metric);
}

inline QString formatValue(float v, const std::string& unit) {
  QString text = QString::number(static_cast<double>(v), 'g', 4);
  if (!unit.empty()) text += QLatin1Char(' ') + QString::fromStdString(unit);
  return text;
}

// A round step (1, 2, 5 x 10^k frames) whose ticks lie at least `minPixels` apart.
inline int niceStep(double pixelsPerFrame, double minPixels) {
  for (int scale = 1;; scale *= 10)
    for (const int m : {1, 2, 5})
      if (m * scale * pixelsPerFrame >= minPixels || m * scale >= 1000000000 / 10) return m * scale;
}

}  // namespace timeline_style

using namespace timeline_style;

// The painted part: ruler with the cursor, the strip rows (label column on the left), legend.
class TimelineCanvas : public QWidget {
 public:
  explicit TimelineCanvas(QWidget* parent) : QWidget(parent) {
    // Focus on a click only, for Esc (clear the selection); other keys go on to the window.
    setFocusPolicy(Qt::ClickFocus);
    setAttribute(Qt::WA_OpaquePaintEvent);
    setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
  }

  std::function<void(int)> onFrameRequested;
  std::function<void(int)> onScrollBy;  // rows
  std::function<QString(const QPoint&)> toolTipAt;
  std::function<void(int, int)> onRangeSelected;
  std::function<void()> onRangeCleared;

  // Per-frame badness of every track, -1 for no value; then the images at the current width.
  // `before` (may be null): the same tracks from before a re-run, coloured on the current
  // tracks' scale so a colour means the same value in both strips.
  void setTracks(const review::QualityTracks& tracks, int numFrames, const review::QualityTracks* before) {
    numFrames_ = std::max(0, numFrames);
    badness_.clear();
    compare_.clear();
    labels_.clear();
    labelWidth_ = 0;
    comparing_ = before != nullptr;
    const QFontMetrics fm(font());
    for (const auto& t : tracks.tracks) {
      std::vector<float> b(static_cast<std::size_t>(numFrames_), -1.f);
      for (int f = 0; f < numFrames_; ++f)
        if (const auto v = t.badness(f)) b[static_cast<std::size_t>(f)] = *v;
      badness_.push_back(std::move(b));
      compare_.emplace_back();
      if (before)
        for (const auto& old : before->tracks)
          if (old.stage == t.stage && old.subject == t.subject && old.metric == t.metric) {
            review::QualityTrack scaled = t;  // the current anchors, the old values
            scaled.values = old.values;
            auto& c = compare_.back();
            c.assign(static_cast<std::size_t>(numFrames_), -1.f);
            for (int f = 0; f < numFrames_; ++f)
              if (const auto v = scaled.badness(f)) c[static_cast<std::size_t>(f)] = *v;
            break;
          }
      labels_.push_back(trackLabel(t));
      labelWidth_ = std::max(labelWidth_, fm.horizontalAdvance(labels_.back()));
    }
    labelWidth_ = std::clamp(labelWidth_ + 12, 90, 280);
    rowOffset_ = std::min(rowOffset_, maxRowOffset());
    rebuildImages();
    updateGeometry();
    update();
  }

  // Only the old and the new cursor columns are repainted: while playing, the strips do not
  // change, and the window's GL composition pays for every dirty pixel.
  void setFrame(int f) {
    if (f == frame_) return;
    const auto column = [this](int frame) {
      const int x = static_cast<int>(xOf(frame + 0.5));
      return QRect(x - 7, 0, 15, height());
    };
    const QRect before = column(frame_);
    frame_ = f;
    update(before);
    update(column(frame_));
  }
  // The selected frames [begin, end); begin == end: none.
  void setSelection(int begin, int end) {
    if (begin == selBegin_ && end == selEnd_) return;
    selBegin_ = begin;
    selEnd_ = end;
    update();
  }
  bool hasSelection() const { return selEnd_ > selBegin_; }
  // By the user (click, Esc, the clear button): the owner hears of it.
  void clearSelection() {
    setSelection(0, 0);
    if (onRangeCleared) onRangeCleared();
  }
  int selectionBegin() const { return selBegin_; }
  int selectionEnd() const { return selEnd_; }
  bool comparing() const { return comparing_; }
  int rowPitch() const { return comparing_ ? kRowPitch + kCompareHeight + 1 : kRowPitch; }
  int rowBodyHeight() const { return comparing_ ? kRowHeight + kCompareHeight + 1 : kRowHeight; }

  void setRowOffset(int rows) {
    rowOffset_ = std::clamp(rows, 0, maxRowOffset());
    update();
  }

  int labelWidth() const { return labelWidth_; }
  int rowCount() const { return static_cast<int>(badness_.size()); }
  int visibleRowCapacity() const { return std::max(1, (height() - kRulerHeight - kLegendHeight) / rowPitch()); }
  int maxRowOffset() const { return std::max(0, rowCount() - visibleRowCapacity()); }
  int rowOffset() const { return rowOffset_; }

  QRect framesRect() const {
    return QRect(QPoint(labelWidth_, 0), QPoint(width() - kRightMargin - 1, height() - kLegendHeight - 1));
  }
  // The frame under x (clamped to the recording), -1 without frames.
  int frameAt(int x) const {
    const QRect r = framesRect();
    if (numFrames_ <= 0 || r.width() <= 0) return -1;
    const auto f = static_cast<int>(std::floor(static_cast<double>(x - r.left()) * numFrames_ / r.width()));
    return std::clamp(f, 0, numFrames_ - 1);
  }
  double xOf(double frame) const {
    const QRect r = framesRect();
    return r.left() + frame * r.width() / std::max(1, numFrames_);
  }
  // The track row under y, -1 over the ruler, the legend or below the last row.
  int rowAt(int y) const {
    if (y < kRulerHeight || y >= height() - kLegendHeight) return -1;
    const int local = (y - kRulerHeight) / rowPitch();
    const int row = rowOffset_ + local;
    if ((y - kRulerHeight) % rowPitch() >= rowBodyHeight() + 1 || local >= visibleRowCapacity() || row >= rowCount()) return -1;
    return row;
  }

  QSize sizeHint() const override {
    const int rows = std::clamp(rowCount(), 1, kPreferredRows);
    return {800, kRulerHeight + rows * rowPitch() + kLegendHeight + 2};
  }
  QSize minimumSizeHint() const override { return {300, kRulerHeight + rowPitch() + kLegendHeight + 2}; }

 protected:
  void resizeEvent(QResizeEvent*) override {
    if (imageColumns() != imageColumns_) rebuildImages();
    rowOffset_ = std::min(rowOffset_, maxRowOffset());
    if (onScrollBy) onScrollBy(0);  // let the scroll bar follow the new capacity
  }

  void paintEvent(QPaintEvent*) override {
    QPainter p(this);
    const QPalette& pal = palette();
    p.fillRect(rect(), pal.window());
    const QRect frames = framesRect();
    paintRuler(p, frames);
    paintRows(p, frames);
    paintSelection(p, frames);
    paintCursor(p, frames);
    paintLegend(p);
  }

  // On the ruler a drag only scrubs. On the strips it scrubs too (the cursor follows the drag's
  // end, so the reviewer sees the frame at the edge being chosen) and selects the frames it
  // crossed; a plain click there moves the cursor and clears the selection.
  void mousePressEvent(QMouseEvent* e) override {
    if (e->button() != Qt::LeftButton || e->position().x() < labelWidth_) return;
    dragging_ = true;
    lastRequested_ = -1;
    const QPoint pos = e->position().toPoint();
    selecting_ = pos.y() >= kRulerHeight;
    pressFrame_ = frameAt(pos.x());
    dragMoved_ = false;
    request(pos.x());
  }
  void mouseMoveEvent(QMouseEvent* e) override {
    if (!dragging_ || !(e->buttons() & Qt::LeftButton)) return;
    const int x = e->position().toPoint().x();
    request(x);
    const int f = frameAt(x);
    if (selecting_ && f >= 0 && pressFrame_ >= 0 && (dragMoved_ || f != pressFrame_)) {
      dragMoved_ = true;
      setSelection(std::min(f, pressFrame_), std::max(f, pressFrame_) + 1);
    }
  }
  void mouseReleaseEvent(QMouseEvent* e) override {
    if (e->button() != Qt::LeftButton || !dragging_) return;
    dragging_ = false;
    if (!selecting_) return;
    selecting_ = false;
    if (dragMoved_ && hasSelection()) {
      if (onRangeSelected) onRangeSelected(selBegin_, selEnd_);
    } else if (hasSelection()) {
      clearSelection();
    }
  }
  void keyPressEvent(QKeyEvent* e) override {
    if (e->key() == Qt::Key_Escape && hasSelection()) {
      clearSelection();
      e->accept();
      return;
    }
    e->ignore();  // everything else is the main window's
  }
  void wheelEvent(QWheelEvent* e) override {
    const int steps = e->angleDelta().y() / 120;
    if (steps != 0 && onScrollBy) onScrollBy(-steps);
    e->accept();
  }
  bool event(QEvent* e) override {
    if (e->type() == QEvent::ToolTip) {
      auto* help = static_cast<QHelpEvent*>(e);
      const QString text = toolTipAt ? toolTipAt(help->pos()) : QString();
      if (text.isEmpty()) {
        QToolTip::hideText();
        e->ignore();
      } else {
        QToolTip::showText(help->globalPos(), text, this);
      }
      return true;
    }
    return QWidget::event(e);
  }

 private:
  int imageColumns() const { return std::max(1, std::min(numFrames_, framesRect().width())); }

  // Column c holds the worst frame of [c*N/cols, (c+1)*N/cols); no value at all: transparent.
  void rebuildImages() {
    imageColumns_ = imageColumns();
    images_.clear();
    compareImages_.clear();
    for (const auto& b : badness_) images_.push_back(stripImage(b));
    for (const auto& c : compare_) compareImages_.push_back(c.empty() ? QImage() : stripImage(c));
  }
  QImage stripImage(const std::vector<float>& b) const {
    const int cols = imageColumns_;
    QImage image(cols, 1, QImage::Format_ARGB32_Premultiplied);
    image.fill(Qt::transparent);
    auto* line = reinterpret_cast<QRgb*>(image.scanLine(0));
    for (int c = 0; c < cols && numFrames_ > 0; ++c) {
      const auto begin = static_cast<int>(static_cast<long long>(c) * numFrames_ / cols);
      const auto end = std::max(begin + 1, static_cast<int>(static_cast<long long>(c + 1) * numFrames_ / cols));
      float worst = -1;
      for (int f = begin; f < end; ++f) worst = std::max(worst, b[static_cast<std::size_t>(f)]);
      if (worst >= 0) line[c] = heatColour(worst);
    }
    return image;
  }

  void request(int x) {
    const int f = frameAt(x);
    if (f < 0 || f == lastRequested_) return;
    lastRequested_ = f;
    if (onFrameRequested) onFrameRequested(f);
  }

  void paintRuler(QPainter& p, const QRect& frames) {
    const QPalette& pal = palette();
    p.fillRect(QRect(0, 0, width(), kRulerHeight), pal.button());
    if (numFrames_ <= 0 || frames.width() <= 0) return;
    const double pixelsPerFrame = static_cast<double>(frames.width()) / numFrames_;
    const int labelStep = niceStep(pixelsPerFrame, p.fontMetrics().horizontalAdvance(QStringLiteral("000000")) + 8);
    const int minorStep = labelStep >= 5 ? labelStep / 5 : 1;
    p.setPen(pal.color(QPalette::ButtonText));
    for (int f = 0; f < numFrames_; f += minorStep) {
      const int x = static_cast<int>(xOf(f));
      const bool major = f % labelStep == 0;
      p.drawLine(x, kRulerHeight - (major ? 8 : 4), x, kRulerHeight - 1);
      if (major) p.drawText(x + 2, 2, 60, kRulerHeight - 8, Qt::AlignLeft | Qt::AlignTop, QString::number(f));
    }
    p.drawText(QRect(4, 0, labelWidth_ - 8, kRulerHeight), Qt::AlignLeft | Qt::AlignVCenter,
               rowCount() == 0 ? QStringLiteral("no quality tracks") : QStringLiteral("frame"));
  }

  void paintRows(QPainter& p, const QRect& frames) {
    const QPalette& pal = palette();
    const QBrush noValueFill(QColor(228, 228, 228));
    const QBrush noValueHatch(QColor(160, 160, 160), Qt::BDiagPattern);
    p.setRenderHint(QPainter::SmoothPixmapTransform, false);
    const int last = std::min(rowCount(), rowOffset_ + visibleRowCapacity());
    for (int row = rowOffset_; row < last; ++row) {
      const int y = kRulerHeight + (row - rowOffset_) * rowPitch() + 1;
      const QRect labelRect(4, y, labelWidth_ - 8, kRowHeight);
      p.setPen(pal.color(QPalette::WindowText));
      p.drawText(labelRect, Qt::AlignLeft | Qt::AlignVCenter,
                 p.fontMetrics().elidedText(labels_[static_cast<std::size_t>(row)], Qt::ElideMiddle, labelRect.width()));
      const QRect strip(frames.left(), y, frames.width(), kRowHeight);
      p.fillRect(strip, noValueFill);
      p.fillRect(strip, noValueHatch);
      p.drawImage(strip, images_[static_cast<std::size_t>(row)]);
      if (comparing_) {
        const QRect below(frames.left(), y + kRowHeight + 1, frames.width(), kCompareHeight);
        const QImage& old = compareImages_[static_cast<std::size_t>(row)];
        if (old.isNull()) {
          p.fillRect(below, noValueFill);  // this track did not exist before
        } else {
          p.fillRect(below, noValueFill);
          p.drawImage(below, old);
        }
      }
    }
  }

  // A translucent band over the selected frames with its two ends marked on the ruler.
  void paintSelection(QPainter& p, const QRect& frames) {
    if (!hasSelection() || numFrames_ <= 0) return;
    const int x0 = static_cast<int>(std::lround(xOf(selBegin_)));
    const int x1 = std::max(x0 + 1, static_cast<int>(std::lround(xOf(selEnd_))));
    const int bottom = std::max(kRulerHeight, std::min(frames.bottom(), kRulerHeight + (rowCount() - rowOffset_) * rowPitch()));
    QColor fill = kSelection;
    fill.setAlpha(48);
    p.fillRect(QRect(x0, kRulerHeight, x1 - x0, bottom - kRulerHeight), fill);
    QColor ruler = kSelection;
    ruler.setAlpha(110);
    p.fillRect(QRect(x0, kRulerHeight - 6, x1 - x0, 6), ruler);
    p.setPen(QPen(kSelection, 1));
    p.drawLine(x0, 0, x0, bottom);
    p.drawLine(x1 - 1, 0, x1 - 1, bottom);
    // The range in the CLI's words (half-open A:B), on a chip so the ruler's numbers stay legible.
    const QString text = QStringLiteral("%1:%2  (%3 frames)").arg(selBegin_).arg(selEnd_).arg(selEnd_ - selBegin_);
    QFont f = p.font();
    f.setBold(true);
    p.setFont(f);
    const QFontMetrics fm(f);
    const int w = fm.horizontalAdvance(text) + 10, h = kRulerHeight - 8;
    int cx = x0 + 3;
    if (cx + w > width() - kRightMargin) cx = std::max(labelWidth_, x1 - 3 - w);
    const QRect chip(cx, 1, w, h);
    p.fillRect(chip, kSelection);
    p.setPen(Qt::white);
    p.drawText(chip, Qt::AlignCenter, text);
    p.setFont(font());
  }

  void paintCursor(QPainter& p, const QRect& frames) {
    if (numFrames_ <= 0) return;
    const double x = xOf(frame_ + 0.5);
    const int bottom = std::min(frames.bottom(), kRulerHeight + (rowCount() - rowOffset_) * rowPitch());
    p.setRenderHint(QPainter::Antialiasing, true);
    p.setPen(QPen(QColor(20, 90, 220), 2));
    p.drawLine(QPointF(x, 0), QPointF(x, std::max(bottom, kRulerHeight)));
    p.setBrush(QColor(20, 90, 220));
    const QPointF handle[3] = {{x - 5, 0}, {x + 5, 0}, {x, 7}};
    p.drawPolygon(handle, 3);
    p.setRenderHint(QPainter::Antialiasing, false);
  }

  void paintLegend(QPainter& p) {
    const QPalette& pal = palette();
    const int y = height() - kLegendHeight + 4;
    const int h = kLegendHeight - 8;
    const QFontMetrics fm = p.fontMetrics();
    int x = labelWidth_;
    p.setPen(pal.color(QPalette::WindowText));
    const QString good = QStringLiteral("good");
    p.drawText(x, y - 2, fm.horizontalAdvance(good) + 2, h + 4, Qt::AlignVCenter, good);
    x += fm.horizontalAdvance(good) + 6;
    QLinearGradient ramp(x, 0, x + 90, 0);
    ramp.setColorAt(0, QColor(heatColour(0)));
    ramp.setColorAt(0.5, QColor(heatColour(0.5f)));
    ramp.setColorAt(1, QColor(heatColour(1)));
    p.fillRect(QRect(x, y, 90, h), ramp);
    x += 96;
    const QString bad = QStringLiteral("bad");
    p.drawText(x, y - 2, fm.horizontalAdvance(bad) + 2, h + 4, Qt::AlignVCenter, bad);
    x += fm.horizontalAdvance(bad) + 18;
    const QRect swatch(x, y, 24, h);
    p.fillRect(swatch, QColor(228, 228, 228));
    p.fillRect(swatch, QBrush(QColor(160, 160, 160), Qt::BDiagPattern));
    x += 30;
    const QString none = QStringLiteral("no value");
    p.drawText(x, y - 2, fm.horizontalAdvance(none) + 2, h + 4, Qt::AlignVCenter, none);
    x += fm.horizontalAdvance(none) + 18;
    if (comparing_) {
      // A miniature of a compared row: the current strip over the thin "before" one.
      p.fillRect(QRect(x, y - 1, 24, h - 4), QColor(heatColour(0.1f)));
      p.fillRect(QRect(x, y + h - 4, 24, 3), QColor(heatColour(0.9f)));
      x += 30;
      const QString cmp = QStringLiteral("now / before the re-run (thin)");
      p.drawText(x, y - 2, fm.horizontalAdvance(cmp) + 2, h + 4, Qt::AlignVCenter, cmp);
    }
    if (maxRowOffset() > 0) {
      const QString more = QStringLiteral("rows %1-%2 of %3 (scroll)")
                               .arg(rowOffset_ + 1)
                               .arg(std::min(rowCount(), rowOffset_ + visibleRowCapacity()))
                               .arg(rowCount());
      p.drawText(QRect(0, y - 2, width() - kRightMargin, h + 4), Qt::AlignRight | Qt::AlignVCenter, more);
    }
  }

  int numFrames_ = 0;
  int frame_ = 0;
  int labelWidth_ = 90;
  int rowOffset_ = 0;
  int imageColumns_ = 0;
  bool dragging_ = false;
  bool selecting_ = false;  // the drag started on the strips, not the ruler
  bool dragMoved_ = false;  // it left the frame it started on: a selection, not a click
  int pressFrame_ = -1;
  int lastRequested_ = -1;
  int selBegin_ = 0, selEnd_ = 0;
  bool comparing_ = false;
  std::vector<std::vector<float>> badness_;
  std::vector<std::vector<float>> compare_;  // per row; empty where the track had no "before"
  std::vector<QImage> compareImages_;
  std::vector<QString> labels_;
  std::vector<QImage> images_;
};

}  // namespace hocap::views
