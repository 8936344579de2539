#include "camera_grid.h"

#include <QGridLayout>
#include <cmath>

#include "camera_tile.h"

namespace hocap::views {

CameraGrid::CameraGrid(QWidget* parent) : QWidget(parent), layout_(new QGridLayout(this)) {
  layout_->setContentsMargins(0, 0, 0, 0);
  layout_->setSpacing(2);
  setMinimumSize(480, 360);
}

void CameraGrid::setViews(const review::ReviewData& sequence) {
  for (auto* t : tiles_) delete t;
  tiles_.clear();
  enlarged_ = -1;
  frame_ = -1;
  for (int v = 0; v < sequence.numViews(); ++v) {
    auto* t = new CameraTile(v, QString::fromStdString(sequence.camera(v).serial),
                             sequence.isHoloLens(v) ? QStringLiteral("hololens") : QStringLiteral("realsense"), this);
    connect(t, &CameraTile::clicked, this, &CameraGrid::toggleEnlarged);
    tiles_.push_back(t);
  }
  relayout();
}

// Nine feeds in 3x3; other counts in the smallest near-square grid.
void CameraGrid::relayout() {
  for (auto* t : tiles_) layout_->removeWidget(t);
  for (int r = 0; r < 4; ++r) layout_->setRowStretch(r, 0), layout_->setColumnStretch(r, 0);
  if (enlarged_ >= 0) {
    for (auto* t : tiles_) t->setVisible(t->view() == enlarged_);
    layout_->addWidget(tiles_[static_cast<std::size_t>(enlarged_)], 0, 0);
    layout_->setRowStretch(0, 1);
    layout_->setColumnStretch(0, 1);
    return;
  }
  const int n = static_cast<int>(tiles_.size());
  const int cols = std::max(1, static_cast<int>(std::ceil(std::sqrt(double(n)))));
  for (int i = 0; i < n; ++i) {
    tiles_[static_cast<std::size_t>(i)]->setVisible(true);
    layout_->addWidget(tiles_[static_cast<std::size_t>(i)], i / cols, i % cols);
  }
  for (int r = 0; r < (n + cols - 1) / cols; ++r) layout_->setRowStretch(r, 1);
  for (int c = 0; c < cols; ++c) layout_->setColumnStretch(c, 1);
}

void CameraGrid::showFrame(const GridFrame& frame) {
  frame_ = frame.frame;
  for (std::size_t v = 0; v < tiles_.size() && v < frame.images.size(); ++v)
    tiles_[v]->setImage(frame.images[v], frame.errors[v], frame.frame);
}

void CameraGrid::toggleEnlarged(int view) {
  if (view < 0 || view >= static_cast<int>(tiles_.size())) return;
  const int next = enlarged_ == view ? -1 : view;
  if (enlarged_ >= 0) tiles_[static_cast<std::size_t>(enlarged_)]->setEnlarged(false);
  enlarged_ = next;
  if (enlarged_ >= 0) tiles_[static_cast<std::size_t>(enlarged_)]->setEnlarged(true);
  relayout();
  emit enlargedChanged(enlarged_);
}

}  // namespace hocap::views
