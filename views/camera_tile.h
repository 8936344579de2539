#pragma once
// One camera feed in the grid: the image fitted into the tile, its serial, and what is broken
// when it cannot be shown. Enlarged, it zooms about the mouse (wheel) and pans (drag), as
// image viewers do; zoom and pan are the tile's own, the image stays the prefetcher's.
#include <QImage>
#include <QWidget>

namespace hocap::views {

class CameraTile : public QWidget {
  Q_OBJECT
 public:
  CameraTile(int view, QString serial, QString kind, QWidget* parent = nullptr);

  void setImage(const QImage& image, const QString& error, int frame);
  void setEnlarged(bool on);
  void resetZoom();
  int view() const { return view_; }
  int shownFrame() const { return frame_; }
  const QImage& image() const { return image_; }
  const QString& error() const { return error_; }
  double zoom() const { return zoom_; }

 signals:
  void clicked(int view);

 protected:
  void paintEvent(QPaintEvent*) override;
  void mousePressEvent(QMouseEvent*) override;
  void mouseMoveEvent(QMouseEvent*) override;
  void mouseReleaseEvent(QMouseEvent*) override;
  void wheelEvent(QWheelEvent*) override;

 private:
  QRectF imageRect() const;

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
};

}  // namespace hocap::views
