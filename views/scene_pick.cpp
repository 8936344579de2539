#include "scene_pick.h"

#include <vtkActor.h>
#include <vtkCellPicker.h>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkRenderer.h>

#include <QLineF>

namespace hocap::views {

std::optional<std::pair<int, Eigen::Vector3d>> pickSurface(vtkRenderer* renderer, const std::vector<PickTarget>& targets, std::array<double, 2> display) {
  vtkNew<vtkCellPicker> picker;
  picker->SetTolerance(0.0005);
  picker->PickFromListOn();
  for (const auto& t : targets) picker->AddPickList(t.actor);
  if (targets.empty() || !picker->Pick(display[0], display[1], 0, renderer)) return std::nullopt;
  for (std::size_t k = 0; k < targets.size(); ++k) {
    if (picker->GetActor() != targets[k].actor) continue;
    double world[4] = {0, 0, 0, 1}, local[4];
    picker->GetPickPosition(world);
    vtkNew<vtkMatrix4x4> object_from_world;
    vtkMatrix4x4::Invert(targets[k].world_from_object, object_from_world);
    object_from_world->MultiplyPoint(world, local);
    return std::pair{static_cast<int>(k), Eigen::Vector3d(local[0], local[1], local[2])};
  }
  return std::nullopt;
}

bool ClickOrDrag::releaseIsClick(QPointF at) {
  constexpr double kClickPixels = 4;  // a hand's tremor on a click, not a turn of the view
  const bool click = pressed_at_ && QLineF(*pressed_at_, at).length() < kClickPixels;
  pressed_at_.reset();
  return click;
}

}  // namespace hocap::views
