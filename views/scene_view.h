#pragma once
// The 3D viewport: the rig, the table, the fused point cloud, the posed objects and hands of
// the shown frame. Debian's QVTKOpenGLNativeWidget is Qt5-only, so this QOpenGLWidget bridges
// VTK 9.1 into Qt6 itself (stack-notes.md, "VTK 9.1 inside a Qt6 QOpenGLWidget"). It only draws
// the plain SceneSetup/SceneFrame data it is given; it builds its actors once per setup and
// updates their arrays and matrices per frame, so showing a frame stays cheap.
#include <QImage>
#include <QOpenGLWidget>
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "review/scene_frame.h"

namespace hocap::views {

class SceneView : public QOpenGLWidget {
  Q_OBJECT
 public:
  enum class Layer { Points, Objects, Hands, Cameras, Table };

  explicit SceneView(QWidget* parent = nullptr);
  ~SceneView() override;

  // OpenGL 3.2 core, no multisampling: call before constructing the QApplication.
  static void setDefaultSurfaceFormat();

  void setSetup(const review::SceneSetup& setup);
  void showFrame(const review::SceneFrame& frame);
  int shownFrame() const { return shown_frame_; }

  void resetView();  // looks at the table volume from above-front
  void lookThroughCamera(int index);  // the pose and vertical field of view of setup.cameras[index]
  void setLayerVisible(Layer layer, bool on);

  Eigen::Vector3d cameraPosition() const;
  double lastRenderMs() const { return last_render_ms_; }
  int renderedFrames() const { return rendered_frames_; }
  QImage grabImage() { return grabFramebuffer(); }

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
  void initializeGL() override;
  void resizeGL(int w, int h) override;
  void paintGL() override;

  void mousePressEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void keyPressEvent(QKeyEvent* event) override;
  void keyReleaseEvent(QKeyEvent* event) override;

 private:
  struct Vtk;  // the render window, interactor and every actor: VTK stays out of this header
  void releaseGraphics();
  void forwardMouse(QMouseEvent* event, unsigned long vtkEvent);
  void updateVisibility();

  std::unique_ptr<Vtk> vtk_;
  int shown_frame_ = -1;
  bool frame_pending_ = false;  // a showFrame not yet rendered
  double last_render_ms_ = 0;
  int rendered_frames_ = 0;
  bool in_paint_ = false;
  bool picking_ = false;
  QPointF press_at_{-1, -1};  // a picking press, until it turns into a drag or a click
};

}  // namespace hocap::views
