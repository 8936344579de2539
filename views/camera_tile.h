#pragma once
// One camera feed in the grid: the image fitted into the tile, its serial, and what is broken
// when it cannot be shown. Enlarged, it zooms about the mouse (wheel) and pans (drag), as
// image viewers do; zoom and pan are the tile's own, the image stays the prefetcher's.
#include <QColor>
#include <QImage>
#include <QWidget>
#include <vector>

class QPainter;

namespace hocap::views {

// Something drawn over the feed at a point of the image (normalised 0..1 coordinates, so the
// same marker sits right whatever size the feed was decoded at): a prompt click, a carried
// prompt, a hand joint being dragged.
struct TileMarker {
  // Label: a validation label, a crosshair whose centre stays visible (the click is the point).
  enum Kind { Positive, Negative, Carried, Joint, Label };
  QPointF at;
  Kind kind = Positive;
  QColor color;
  QString label;
};

class CameraTile : public QWidget {
  Q_OBJECT
 public:
  CameraTile(int view, QString serial, QString kind, QWidget* parent = nullptr);

  void setImage(const QImage& image, const QString& error, int frame);
  void setEnlarged(bool on);
  void setTitle(const QString& serial);  // a tile that shows one camera after another
  void resetZoom();
  int view() const { return view_; }
  int shownFrame() const { return frame_; }
  const QImage& image() const { return image_; }
  const QString& error() const { return error_; }
  double zoom() const { return zoom_; }

  // Editing (prompts, brush, keypoint drags): the mouse goes to the editor instead of
  // enlarging and panning; the wheel still zooms an enlarged feed.
  void setEditing(bool on);
  bool editing() const { return editing_; }
  // Drawn over the image, crisp at any zoom: an ARGB mask overlay scaled with the image, and markers.
  void setAnnotation(const QImage& overlay, std::vector<TileMarker> markers);
  const QImage& overlay() const { return overlay_; }
  const std::vector<TileMarker>& markers() const { return markers_; }
  // A widget point as normalised image coordinates (0..1 across the image), and back.
  QPointF toImage(const QPointF& widgetPoint) const;
  QPointF toWidget(const QPointF& imagePoint) const;
  // The brush cursor's radius in normalised image units (0: none).
  void setBrush(double radius) { brush_ = radius; update(); }

 signals:
  void clicked(int view);
  // Editing only; `at` in normalised image coordinates.
  void pointerPressed(int view, QPointF at, Qt::MouseButton button, Qt::KeyboardModifiers modifiers);
  void pointerMoved(int view, QPointF at, Qt::MouseButtons buttons);
  void pointerReleased(int view, QPointF at, Qt::MouseButton button);
  void pointerDoubleClicked(int view, QPointF at);

 protected:
  void paintEvent(QPaintEvent*) override;
  void mousePressEvent(QMouseEvent*) override;
  void mouseMoveEvent(QMouseEvent*) override;
  void mouseReleaseEvent(QMouseEvent*) override;
  void mouseDoubleClickEvent(QMouseEvent*) override;
  void leaveEvent(QEvent*) override;
  void wheelEvent(QWheelEvent*) override;

 private:
  QRectF imageRect() const;
  void paintMarkers(QPainter& p) const;

  int view_;
  QString serial_, kind_;
  QImage image_;
  QString error_;
  int frame_ = -1;
  bool enlarged_ = false;
  double zoom_ = 1.0;
  QPointF pan_;  // widget pixels
  QPointF pressAt_, panAtPress_;
  bool dragged_ = false;
  bool editing_ = false;
  QImage overlay_;
  std::vector<TileMarker> markers_;
  double brush_ = 0;
  QPointF hover_{-1, -1};  // widget pixels; for the brush cursor
};

}  // namespace hocap::views
