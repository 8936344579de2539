#pragma once
// Picking in the 3D view: which posed object lies under a point of the view, and where on it in
// the object's own frame (what a keypoint is stored in); and telling a click, which picks, from
// a drag, which turns the view.
#include <Eigen/Core>
#include <QPointF>
#include <array>
#include <optional>
#include <utility>
#include <vector>

class vtkActor;
class vtkMatrix4x4;
class vtkRenderer;

namespace hocap::views {

struct PickTarget {
  vtkActor* actor = nullptr;
  vtkMatrix4x4* world_from_object = nullptr;
};

// `display`: device pixels, y up (VtkWidget::displayPoint). The index into `targets` and the
// hit in that object's frame; none when no target is under the point.
std::optional<std::pair<int, Eigen::Vector3d>> pickSurface(vtkRenderer* renderer, const std::vector<PickTarget>& targets,
                                                           std::array<double, 2> display);

// A press that ends within a few pixels of where it began is a click.
class ClickOrDrag {
 public:
  void press(QPointF at) { pressed_at_ = at; }
  // True when the press at `at` ends a click; forgets the press either way.
  bool releaseIsClick(QPointF at);

 private:
  std::optional<QPointF> pressed_at_;
};

}  // namespace hocap::views
