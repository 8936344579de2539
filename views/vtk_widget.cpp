// The bridge follows stack-notes.md. VTK asks the embedding toolkit about its context through
// window events (make current, is current, supports OpenGL), answered here with Qt's context.
#include "vtk_widget.h"

#include <vtkCallbackCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkNew.h>
#include <vtkOpenGLState.h>
#include <vtkProp.h>
#include <vtkRenderer.h>

#include <QElapsedTimer>
#include <QKeyEvent>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QSurfaceFormat>
#include <QWheelEvent>
#include <QtGui/qopengl.h>
#include <algorithm>
#include <cmath>

namespace hocap::views {

struct VtkWidget::Bridge {
  vtkNew<vtkGenericOpenGLRenderWindow> window;
  vtkNew<vtkGenericRenderWindowInteractor> interactor;
  vtkNew<vtkInteractorStyleTrackballCamera> style;
  vtkNew<vtkRenderer> renderer;
  QSurface* surface = nullptr;  // Qt's surface of the widget's context, for WindowMakeCurrentEvent
  bool ready = false;           // between initializeGL and the context's destruction

  static void onWindowEvent(vtkObject*, unsigned long event, void* clientData, void* callData);
};

void VtkWidget::Bridge::onWindowEvent(vtkObject*, unsigned long event, void* clientData, void* callData) {
  auto* widget = static_cast<VtkWidget*>(clientData);
  QOpenGLContext* context = widget->context();
  switch (event) {
    case vtkCommand::WindowMakeCurrentEvent:
      // Not QOpenGLWidget::makeCurrent(): that rebinds Qt's FBO behind VTK's back.
      if (context && QOpenGLContext::currentContext() != context) context->makeCurrent(widget->bridge_->surface);
      break;
    case vtkCommand::WindowIsCurrentEvent:
      *static_cast<bool*>(callData) = context && QOpenGLContext::currentContext() == context;
      break;
    case vtkCommand::WindowSupportsOpenGLEvent:
    case vtkCommand::WindowIsDirectEvent:
      *static_cast<int*>(callData) = 1;
      break;
    case vtkCommand::WindowFrameEvent:  // VTK finished a frame outside paintGL: show it
    case vtkCommand::RenderEvent:       // the interactor style moved the camera
      if (!widget->in_paint_) widget->update();
      break;
    default:
      break;
  }
}

VtkWidget::VtkWidget(QWidget* parent) : QOpenGLWidget(parent), bridge_(std::make_unique<Bridge>()) {
  setFocusPolicy(Qt::StrongFocus);
  setMouseTracking(true);
  auto& b = *bridge_;
  b.window->SetFrameBlitModeToNoBlit();
  b.window->SetReadyForRendering(false);  // until initializeGL has a context
  b.window->SetMultiSamples(0);
  b.window->AddRenderer(b.renderer);
  b.interactor->SetRenderWindow(b.window);
  b.interactor->SetInteractorStyle(b.style);
  b.interactor->EnableRenderOff();  // only paintGL renders

  vtkNew<vtkCallbackCommand> callback;
  callback->SetClientData(this);
  callback->SetCallback(&Bridge::onWindowEvent);
  for (unsigned long event : {vtkCommand::WindowMakeCurrentEvent, vtkCommand::WindowIsCurrentEvent, vtkCommand::WindowSupportsOpenGLEvent,
                              vtkCommand::WindowIsDirectEvent, vtkCommand::WindowFrameEvent})
    b.window->AddObserver(event, callback);
  b.interactor->AddObserver(vtkCommand::RenderEvent, callback);
}

VtkWidget::~VtkWidget() {
  if (context()) disconnect(context(), nullptr, this, nullptr);
  releaseGraphics();
}

void VtkWidget::setDefaultSurfaceFormat() {
  QSurfaceFormat format;
  format.setRenderableType(QSurfaceFormat::OpenGL);
  format.setVersion(3, 2);
  format.setProfile(QSurfaceFormat::CoreProfile);
  format.setSwapBehavior(QSurfaceFormat::DoubleBuffer);
  format.setRedBufferSize(8);
  format.setGreenBufferSize(8);
  format.setBlueBufferSize(8);
  format.setAlphaBufferSize(8);
  format.setDepthBufferSize(24);
  format.setStencilBufferSize(8);
  format.setSamples(0);
  QSurfaceFormat::setDefaultFormat(format);
}

vtkRenderer* VtkWidget::renderer() const { return bridge_->renderer; }

void VtkWidget::releaseProp(vtkProp* prop) {
  if (!bridge_->ready || !prop) return;
  makeCurrent();
  prop->ReleaseGraphicsResources(bridge_->window);
  doneCurrent();
}

std::array<double, 2> VtkWidget::displayPoint(QPointF at) const {
  const double dpr = devicePixelRatioF();
  return {at.x() * dpr, (height() - at.y()) * dpr};
}

void VtkWidget::releaseGraphics() {
  if (!bridge_ || !bridge_->ready) return;
  makeCurrent();
  bridge_->window->Finalize();
  bridge_->window->SetReadyForRendering(false);
  bridge_->ready = false;
  doneCurrent();
}

void VtkWidget::initializeGL() {
  auto& b = *bridge_;
  b.surface = context()->surface();
  // A reparented widget gets a new context: release VTK's objects in the old one first.
  connect(context(), &QOpenGLContext::aboutToBeDestroyed, this, &VtkWidget::releaseGraphics, Qt::UniqueConnection);
  const double dpr = devicePixelRatioF();
  b.window->SetOwnContext(0);
  b.window->SetSize(std::max(1, static_cast<int>(std::lround(width() * dpr))), std::max(1, static_cast<int>(std::lround(height() * dpr))));
  b.window->OpenGLInitContext();
  b.window->SetReadyForRendering(true);
  b.ready = true;
  b.interactor->Initialize();
}

void VtkWidget::resizeGL(int, int) {
  const double dpr = devicePixelRatioF();
  const int w = std::max(1, static_cast<int>(std::lround(width() * dpr)));
  const int h = std::max(1, static_cast<int>(std::lround(height() * dpr)));
  bridge_->window->SetSize(w, h);
  bridge_->interactor->UpdateSize(w, h);
  bridge_->window->SetDPI(std::max(1, static_cast<int>(std::lround(72 * dpr))));
}

void VtkWidget::paintGL() {
  auto& b = *bridge_;
  if (!b.ready) return;
  in_paint_ = true;
  vtkOpenGLState* state = b.window->GetState();
  state->Reset();
  state->Push();
  state->vtkglDepthFunc(GL_LEQUAL);  // Qt leaves GL_LESS; VTK expects GL_LEQUAL
  b.renderer->ResetCameraClippingRange();
  QElapsedTimer timer;
  timer.start();
  b.window->Render();
  last_render_ms_ = static_cast<double>(timer.nsecsElapsed()) / 1e6;

  const int* size = b.window->GetSize();
  state->vtkglBindFramebuffer(GL_DRAW_FRAMEBUFFER, defaultFramebufferObject());
  state->vtkglDrawBuffer(GL_COLOR_ATTACHMENT0);
  b.window->BlitDisplayFramebuffer(0, 0, 0, size[0], size[1], 0, 0, size[0], size[1], GL_COLOR_BUFFER_BIT, GL_NEAREST);
  // The widget is composited by Qt: make it opaque whatever alpha VTK left.
  state->vtkglColorMask(false, false, false, true);
  state->vtkglClearColor(0, 0, 0, 1);
  state->vtkglClear(GL_COLOR_BUFFER_BIT);
  state->Pop();
  in_paint_ = false;
  rendered();
}

void VtkWidget::forwardMouse(QMouseEvent* event, unsigned long vtkEvent) {
  const double dpr = devicePixelRatioF();
  const QPointF p = event->position();
  auto* iren = bridge_->interactor.Get();
  const auto modifiers = event->modifiers();
  iren->SetEventInformationFlipY(static_cast<int>(std::lround(p.x() * dpr)), static_cast<int>(std::lround(p.y() * dpr)),
                                 (modifiers & Qt::ControlModifier) ? 1 : 0, (modifiers & Qt::ShiftModifier) ? 1 : 0);
  iren->SetAltKey((modifiers & Qt::AltModifier) ? 1 : 0);
  iren->InvokeEvent(vtkEvent, event);
}

void VtkWidget::mousePressEvent(QMouseEvent* event) {
  switch (event->button()) {
    case Qt::LeftButton: forwardMouse(event, vtkCommand::LeftButtonPressEvent); break;
    case Qt::MiddleButton: forwardMouse(event, vtkCommand::MiddleButtonPressEvent); break;
    case Qt::RightButton: forwardMouse(event, vtkCommand::RightButtonPressEvent); break;
    default: break;
  }
  event->accept();
}

void VtkWidget::mouseReleaseEvent(QMouseEvent* event) {
  switch (event->button()) {
    case Qt::LeftButton: forwardMouse(event, vtkCommand::LeftButtonReleaseEvent); break;
    case Qt::MiddleButton: forwardMouse(event, vtkCommand::MiddleButtonReleaseEvent); break;
    case Qt::RightButton: forwardMouse(event, vtkCommand::RightButtonReleaseEvent); break;
    default: break;
  }
  event->accept();
}

void VtkWidget::mouseMoveEvent(QMouseEvent* event) {
  forwardMouse(event, vtkCommand::MouseMoveEvent);
  event->accept();
}

void VtkWidget::wheelEvent(QWheelEvent* event) {
  const int delta = event->angleDelta().y();
  if (delta != 0) {
    const double dpr = devicePixelRatioF();
    const QPointF p = event->position();
    auto* iren = bridge_->interactor.Get();
    iren->SetEventInformationFlipY(static_cast<int>(std::lround(p.x() * dpr)), static_cast<int>(std::lround(p.y() * dpr)),
                                   (event->modifiers() & Qt::ControlModifier) ? 1 : 0, (event->modifiers() & Qt::ShiftModifier) ? 1 : 0);
    iren->InvokeEvent(delta > 0 ? vtkCommand::MouseWheelForwardEvent : vtkCommand::MouseWheelBackwardEvent, event);
  }
  event->accept();
}

// Keys reach the style as KeyPress/KeyRelease only, never as CharEvent: the style's char
// commands ('3' stereo, 'e'/'q' exit, 'w' wireframe...) would act behind the GUI's back.
void VtkWidget::forwardKey(QKeyEvent* event, unsigned long vtkEvent) {
  const QByteArray text = event->text().toLatin1();
  auto* iren = bridge_->interactor.Get();
  iren->SetKeyEventInformation((event->modifiers() & Qt::ControlModifier) ? 1 : 0, (event->modifiers() & Qt::ShiftModifier) ? 1 : 0,
                               text.isEmpty() ? '\0' : text[0], vtkEvent == vtkCommand::KeyPressEvent && event->isAutoRepeat() ? 1 : 0,
                               text.isEmpty() ? nullptr : text.constData());
  iren->InvokeEvent(vtkEvent, event);
}

void VtkWidget::keyPressEvent(QKeyEvent* event) {
  forwardKey(event, vtkCommand::KeyPressEvent);
  QOpenGLWidget::keyPressEvent(event);
}

void VtkWidget::keyReleaseEvent(QKeyEvent* event) {
  forwardKey(event, vtkCommand::KeyReleaseEvent);
  QOpenGLWidget::keyReleaseEvent(event);
}

}  // namespace hocap::views
