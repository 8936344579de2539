#include "camera_tile.h"

#include <QMouseEvent>
#include <QPainter>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>

namespace hocap::views {

CameraTile::CameraTile(int view, QString serial, QString kind, QWidget* parent)
    : QWidget(parent), view_(view), serial_(std::move(serial)), kind_(std::move(kind)) {
  setMinimumSize(120, 90);
  setAttribute(Qt::WA_OpaquePaintEvent);
  setToolTip(QStringLiteral("%1 (%2): click to enlarge, key %3").arg(serial_, kind_).arg(view_ + 1));
}

void CameraTile::setImage(const QImage& image, const QString& error, int frame) {
  image_ = image;
  error_ = error;
  frame_ = frame;
  update();
}

void CameraTile::setTitle(const QString& serial) {
  serial_ = serial;
  update();
}

void CameraTile::setEnlarged(bool on) {
  enlarged_ = on;
  resetZoom();
}

void CameraTile::setEditing(bool on) {
  editing_ = on;
  setMouseTracking(on);
  setCursor(on ? Qt::CrossCursor : Qt::ArrowCursor);
  update();
}

void CameraTile::setAnnotation(const QImage& overlay, std::vector<TileMarker> markers) {
  overlay_ = overlay;
  markers_ = std::move(markers);
  update();
}

QPointF CameraTile::toImage(const QPointF& w) const {
  const QRectF r = imageRect();
  if (r.isEmpty()) return {-1, -1};
  return {(w.x() - r.left()) / r.width(), (w.y() - r.top()) / r.height()};
}

QPointF CameraTile::toWidget(const QPointF& i) const {
  const QRectF r = imageRect();
  return {r.left() + i.x() * r.width(), r.top() + i.y() * r.height()};
}

void CameraTile::resetZoom() {
  zoom_ = 1.0;
  pan_ = {};
  update();
}

// The image fitted into the tile keeping its aspect, then zoomed and panned.
QRectF CameraTile::imageRect() const {
  if (image_.isNull()) return {};
  const double s = std::min(width() / double(image_.width()), height() / double(image_.height())) * zoom_;
  const QSizeF size(image_.width() * s, image_.height() * s);
  const QPointF topLeft((width() - size.width()) / 2 + pan_.x(), (height() - size.height()) / 2 + pan_.y());
  return {topLeft, size};
}

void CameraTile::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), QColor(24, 24, 28));
  if (!image_.isNull()) {
    p.setRenderHint(QPainter::SmoothPixmapTransform, zoom_ < 2.0);
    p.drawImage(imageRect(), image_);
    if (!overlay_.isNull()) p.drawImage(imageRect(), overlay_);
  }
  paintMarkers(p);
  const QColor label = error_.isEmpty() ? QColor(255, 255, 255) : QColor(255, 120, 110);
  const QString title = QStringLiteral("%1  %2").arg(view_ + 1).arg(serial_) + (kind_ == "hololens" ? QStringLiteral("  HoloLens") : QString());
  QFont f = font();
  f.setPointSizeF(std::max(7.0, std::min(11.0, height() / 22.0)));
  p.setFont(f);
  const QRect titleRect(4, 2, p.fontMetrics().horizontalAdvance(title) + 10, p.fontMetrics().height() + 2);
  p.fillRect(titleRect, QColor(0, 0, 0, 150));
  p.setPen(label);
  p.drawText(titleRect.adjusted(5, 0, 0, 0), Qt::AlignVCenter | Qt::AlignLeft, title);
  if (!error_.isEmpty()) {
    // What is broken, where the picture would be: a user sees it without opening a log.
    const QRect box = rect().adjusted(8, titleRect.bottom() + 6, -8, -8);
    p.setPen(QColor(255, 120, 110));
    const QRect text = p.boundingRect(box, Qt::AlignCenter | Qt::TextWordWrap, error_);
    p.fillRect(text.adjusted(-6, -4, 6, 4), QColor(40, 0, 0, 200));
    p.drawText(box, Qt::AlignCenter | Qt::TextWordWrap, error_);
  }
  if (enlarged_ && zoom_ != 1.0) {
    p.setPen(Qt::white);
    p.drawText(rect().adjusted(0, 0, -8, -6), Qt::AlignRight | Qt::AlignBottom, QStringLiteral("%1x").arg(zoom_, 0, 'f', 1));
  }
}

void CameraTile::paintMarkers(QPainter& p) const {
  p.setRenderHint(QPainter::Antialiasing, true);
  const double r = std::clamp(height() / 60.0, 4.0, 9.0);
  for (const auto& m : markers_) {
    const QPointF c = toWidget(m.at);
    p.setPen(QPen(Qt::black, 3));
    switch (m.kind) {
      case TileMarker::Positive:
      case TileMarker::Negative: {
        // Filled discs with a + or -, the marks people know from SAM's demos.
        p.setBrush(m.kind == TileMarker::Positive ? QColor(40, 200, 80) : QColor(230, 60, 60));
        p.setPen(QPen(Qt::white, 1.5));
        p.drawEllipse(c, r, r);
        p.drawLine(c - QPointF(r * 0.55, 0), c + QPointF(r * 0.55, 0));
        if (m.kind == TileMarker::Positive) p.drawLine(c - QPointF(0, r * 0.55), c + QPointF(0, r * 0.55));
        break;
      }
      case TileMarker::Carried:
        // A ring, not a disc: carried from another view's click, not clicked here. White over
        // black reads on any object colour.
        p.setBrush(Qt::NoBrush);
        p.setPen(QPen(Qt::black, 3));
        p.drawEllipse(c, r * 0.7, r * 0.7);
        p.setPen(QPen(m.color.isValid() ? m.color.lighter(160) : QColor(230, 255, 230), 1.5));
        p.drawEllipse(c, r * 0.7, r * 0.7);
        break;
      case TileMarker::Joint:
        p.setBrush(m.color.isValid() ? m.color : QColor(255, 220, 0));
        p.setPen(QPen(Qt::black, 1));
        p.drawRect(QRectF(c - QPointF(r * 0.6, r * 0.6), QSizeF(r * 1.2, r * 1.2)));
        break;
      case TileMarker::Label: {
        const QColor col = m.color.isValid() ? m.color : QColor(255, 220, 0);
        p.setBrush(Qt::NoBrush);
        for (const auto& [pen, width] : {std::pair{QColor(0, 0, 0), 3.0}, std::pair{col, 1.5}}) {
          p.setPen(QPen(pen, width));
          p.drawEllipse(c, r * 0.8, r * 0.8);
          for (const QPointF d : {QPointF(1, 0), QPointF(-1, 0), QPointF(0, 1), QPointF(0, -1)}) p.drawLine(c + d * r * 0.35, c + d * r * 1.5);
        }
        break;
      }
    }
    if (!m.label.isEmpty()) {
      p.setPen(Qt::white);
      p.drawText(c + QPointF(r + 2, -r), m.label);
    }
  }
  if (editing_ && brush_ > 0 && hover_.x() >= 0) {
    const QRectF ir = imageRect();
    p.setBrush(Qt::NoBrush);
    p.setPen(QPen(QColor(255, 255, 255, 200), 1));
    p.drawEllipse(hover_, brush_ * ir.width(), brush_ * ir.width());
  }
  p.setRenderHint(QPainter::Antialiasing, false);
}

void CameraTile::mouseDoubleClickEvent(QMouseEvent* e) {
  if (editing_) emit pointerDoubleClicked(view_, toImage(e->position()));
}

void CameraTile::leaveEvent(QEvent*) {
  hover_ = {-1, -1};
  if (editing_) update();
}

void CameraTile::mousePressEvent(QMouseEvent* e) {
  if (editing_) {
    emit pointerPressed(view_, toImage(e->position()), e->button(), e->modifiers());
    return;
  }
  pressAt_ = e->position();
  panAtPress_ = pan_;
  dragged_ = false;
}

void CameraTile::mouseMoveEvent(QMouseEvent* e) {
  if (editing_) {
    hover_ = e->position();
    if (brush_ > 0) update();
    emit pointerMoved(view_, toImage(e->position()), e->buttons());
    return;
  }
  if (!(e->buttons() & Qt::LeftButton)) return;
  const QPointF d = e->position() - pressAt_;
  if (std::hypot(d.x(), d.y()) > 4) dragged_ = true;
  if (enlarged_ && dragged_) {
    pan_ = panAtPress_ + d;
    update();
  }
}

void CameraTile::mouseReleaseEvent(QMouseEvent* e) {
  if (editing_) {
    emit pointerReleased(view_, toImage(e->position()), e->button());
    return;
  }
  if (e->button() == Qt::LeftButton && !dragged_) emit clicked(view_);
}

// Zoom about the point under the mouse, as image viewers do.
void CameraTile::wheelEvent(QWheelEvent* e) {
  if (!enlarged_ || image_.isNull()) return;
  const double factor = std::pow(1.0015, e->angleDelta().y());
  const double next = std::clamp(zoom_ * factor, 1.0, 16.0);
  const QPointF centre(width() / 2.0, height() / 2.0);
  const QPointF m = e->position() - centre;
  pan_ = m - (m - pan_) * (next / zoom_);
  zoom_ = next;
  if (zoom_ == 1.0) pan_ = {};
  update();
}

}  // namespace hocap::views
