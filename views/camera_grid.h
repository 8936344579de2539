#pragma once
// All camera feeds of a sequence at one frame: the eight RealSense views and the HoloLens in a
// 3x3 grid (HO-Cap's nine), or one of them enlarged. The grid shows what the prefetcher decoded;
// it never reads a file itself.
#include <QWidget>
#include <vector>

#include "frame_prefetcher.h"

class QGridLayout;

namespace hocap::views {

class CameraTile;

class CameraGrid : public QWidget {
  Q_OBJECT
 public:
  explicit CameraGrid(QWidget* parent = nullptr);

  // One tile per view of `data` (serials and kinds); clears what was shown.
  void setViews(const review::ReviewData& sequence);
  void showFrame(const GridFrame& frame);
  int shownFrame() const { return frame_; }
  int enlarged() const { return enlarged_; }  // -1 = grid
  int tileCount() const { return static_cast<int>(tiles_.size()); }
  CameraTile* tile(int view) const { return tiles_[static_cast<std::size_t>(view)]; }

 public slots:
  void toggleEnlarged(int view);  // the enlarged view back to the grid, or `view` enlarged

 signals:
  void enlargedChanged(int view);  // -1 = back to the grid

 private:
  void relayout();

  QGridLayout* layout_;
  std::vector<CameraTile*> tiles_;
  int enlarged_ = -1;
  int frame_ = -1;
};

}  // namespace hocap::views
