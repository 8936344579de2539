#pragma once
// The 3D viewport: the rig, the table, the fused point cloud, the posed objects and hands of
// the shown frame, drawn by VTK in a VtkWidget. It only draws the plain SceneSetup/SceneFrame
// data it is given; it builds its actors once per setup and updates their arrays and matrices
// per frame, so showing a frame stays cheap.
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "review/scene_frame.h"
#include "scene_pick.h"
#include "vtk_widget.h"

namespace hocap::views {

class SceneView : public VtkWidget {
  Q_OBJECT
 public:
  enum class Layer { Points, Objects, Hands, Cameras, Table };

  explicit SceneView(QWidget* parent = nullptr);
  ~SceneView() override;

  void setSetup(const review::SceneSetup& setup);
  void showFrame(const review::SceneFrame& frame);
  int shownFrame() const { return shown_frame_; }

  void resetView();  // looks at the table volume from above-front
  void lookThroughCamera(int index);  // the pose and vertical field of view of setup.cameras[index]
  void setLayerVisible(Layer layer, bool on);

  Eigen::Vector3d cameraPosition() const;
  int renderedFrames() const { return rendered_frames_; }

  // Keypoint picking: a left click that does not drag picks the posed object under the cursor
  // instead of turning the view (objectPicked); dragging still turns it.
  void setPicking(bool on);
  bool picking() const { return picking_; }
  // The object under widget point `at`: its index and the point hit, in the object's frame.
  std::optional<std::pair<int, Eigen::Vector3d>> pickObject(QPointF at);
  // Spheres on object `object` at these points of its frame, moving with it; none: no markers.
  void setObjectMarkers(int object, const std::vector<Eigen::Vector3d>& points);

 signals:
  void frameRendered(int frame);
  void objectPicked(int object, Eigen::Vector3d objectPoint);

 protected:
  void rendered() override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void keyPressEvent(QKeyEvent* event) override;

 private:
  struct Vtk;  // every actor: VTK stays out of this header
  void updateVisibility();

  std::unique_ptr<Vtk> vtk_;
  int shown_frame_ = -1;
  bool frame_pending_ = false;  // a showFrame not yet rendered
  int rendered_frames_ = 0;
  bool picking_ = false;
  ClickOrDrag click_;  // a picking press, until it turns into a drag or a click
};

}  // namespace hocap::views
