#pragma once
// VTK drawn inside a Qt6 widget. Debian's QVTKOpenGLNativeWidget is Qt5-only, so this
// QOpenGLWidget bridges VTK 9.1 into Qt6 itself (stack-notes.md, "VTK 9.1 inside a Qt6
// QOpenGLWidget"): VTK renders into its own framebuffers inside Qt's context, paintGL blits
// VTK's display framebuffer into the widget's, and Qt's mouse, wheel and key events reach a
// trackball interactor style. What is drawn is the subclass's business: it adds props to
// renderer(). VTK stays out of this header.
#include <QImage>
#include <QOpenGLWidget>
#include <array>
#include <memory>

class vtkProp;
class vtkRenderer;

namespace hocap::views {

class VtkWidget : public QOpenGLWidget {
  Q_OBJECT
 public:
  explicit VtkWidget(QWidget* parent = nullptr);
  ~VtkWidget() override;

  // OpenGL 3.2 core, no multisampling: call before constructing the QApplication.
  static void setDefaultSurfaceFormat();

  vtkRenderer* renderer() const;
  // Frees a prop's graphics resources in this widget's context; call before dropping a prop
  // the renderer held (nothing to do before the first paint or after the context went).
  void releaseProp(vtkProp* prop);
  // Where VTK's picking and display coordinates put a widget point (device pixels, y up).
  std::array<double, 2> displayPoint(QPointF widgetPoint) const;

  double lastRenderMs() const { return last_render_ms_; }
  QImage grabImage() { return grabFramebuffer(); }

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

  // After each paint that rendered: the subclass's bookkeeping (a frame shown, a signal).
  virtual void rendered() {}

 private:
  struct Bridge;  // render window, interactor, style, renderer
  void releaseGraphics();
  void forwardMouse(QMouseEvent* event, unsigned long vtkEvent);
  void forwardKey(QKeyEvent* event, unsigned long vtkEvent);

  std::unique_ptr<Bridge> bridge_;
  bool in_paint_ = false;
  double last_render_ms_ = 0;
};

}  // namespace hocap::views
