#pragma once
// How well the streams of an imported bag line up: per frame, each stream's stamp minus the
// master camera's, one line per stream, inside dashed lines at the tolerance. Gaps (a kept
// frame without a message of that stream) show as red ticks on the frame axis.
#include <QWidget>
#include <vector>

namespace hocap::views {

class SyncOffsetPlot : public QWidget {
  Q_OBJECT
 public:
  explicit SyncOffsetPlot(QWidget* parent = nullptr);
  // offsets[stream][frame] in ms (NaN: none); tolerance: the largest of the RealSense streams'.
  void setOffsets(QStringList names, std::vector<std::vector<double>> offsets, double toleranceMs);
  int streamCount() const { return static_cast<int>(offsets_.size()); }
  int gapCount() const;
  QSize sizeHint() const override { return {640, 180}; }

 protected:
  void paintEvent(QPaintEvent*) override;

 private:
  QStringList names_;
  std::vector<std::vector<double>> offsets_;
  double tolerance_ = 0;
};

}  // namespace hocap::views
