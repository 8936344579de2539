// The Qt6/VTK bridge on its own, under Xvfb: what a renderer holds shows in the widget, the
// mouse reaches VTK's trackball style, and the widget survives a new context (reparenting) and
// props dropped while it runs.
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkNew.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSphereSource.h>

#include <QApplication>
#include <QVBoxLayout>
#include <QtTest>

#include "vtk_widget.h"

using hocap::views::VtkWidget;

namespace {

// Clearly the red sphere (the background is a light grey-blue).
bool isRed(const QColor& c) { return c.red() > 120 && c.green() < 60 && c.blue() < 60; }

int redPixels(const QImage& image) {
  int n = 0;
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x) n += isRed(image.pixelColor(x, y));
  return n;
}

vtkNew<vtkActor> redSphere() {
  vtkNew<vtkSphereSource> sphere;
  sphere->SetRadius(0.5);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(sphere->GetOutputPort());
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(1, 0, 0);
  actor->GetProperty()->SetAmbient(1.0);
  actor->GetProperty()->SetDiffuse(0.0);
  return actor;
}

}  // namespace

class TestVtkWidget : public QObject {
  Q_OBJECT
 private slots:
  void drawsWhatTheRendererHolds();
  void dragTurnsTheCamera();
  void survivesANewContext();
};

void TestVtkWidget::drawsWhatTheRendererHolds() {
  VtkWidget w;
  w.resize(200, 160);
  w.renderer()->SetBackground(0.8, 0.85, 0.9);
  w.show();
  QVERIFY(QTest::qWaitForWindowExposed(&w));
  QCOMPARE(redPixels(w.grabImage()), 0);
  auto sphere = redSphere();
  w.renderer()->AddActor(sphere);
  w.renderer()->ResetCamera();
  w.update();
  const QImage image = w.grabImage();
  QCOMPARE(image.size(), QSize(200, 160) * w.devicePixelRatio());
  const int red = redPixels(image);
  QVERIFY2(red > 2000, qPrintable(QString::number(red)));
  QVERIFY(isRed(image.pixelColor(image.width() / 2, image.height() / 2)));  // the centre is the sphere
  QVERIFY(!isRed(image.pixelColor(2, 2)));                                  // a corner is not
  // A dropped prop is freed in the widget's context and no longer drawn.
  w.releaseProp(sphere);
  w.renderer()->RemoveActor(sphere);
  w.update();
  QCOMPARE(redPixels(w.grabImage()), 0);
}

void TestVtkWidget::dragTurnsTheCamera() {
  VtkWidget w;
  w.resize(200, 160);
  auto sphere = redSphere();
  w.renderer()->AddActor(sphere);
  w.renderer()->ResetCamera();
  w.show();
  QVERIFY(QTest::qWaitForWindowExposed(&w));
  w.grabImage();
  double before[3], after[3];
  w.renderer()->GetActiveCamera()->GetPosition(before);
  QTest::mousePress(&w, Qt::LeftButton, {}, QPoint(100, 80));
  for (int x = 104; x <= 160; x += 8) QTest::mouseMove(&w, QPoint(x, 80));
  QTest::mouseRelease(&w, Qt::LeftButton, {}, QPoint(160, 80));
  w.renderer()->GetActiveCamera()->GetPosition(after);
  const double moved = std::hypot(after[0] - before[0], after[1] - before[1], after[2] - before[2]);
  QVERIFY2(moved > 0.1, qPrintable(QString::number(moved)));
  // Still the sphere in the middle: the trackball turns about it.
  const QImage image = w.grabImage();
  QVERIFY(isRed(image.pixelColor(image.width() / 2, image.height() / 2)));
}

void TestVtkWidget::survivesANewContext() {
  QWidget first, second;
  auto* w = new VtkWidget(&first);
  w->resize(200, 160);
  auto sphere = redSphere();
  w->renderer()->AddActor(sphere);
  w->renderer()->ResetCamera();
  first.resize(220, 180);
  first.show();
  QVERIFY(QTest::qWaitForWindowExposed(&first));
  QVERIFY(redPixels(w->grabImage()) > 2000);
  // Another top-level window: Qt gives the widget a new context, VTK's objects must follow.
  w->setParent(&second);
  second.resize(220, 180);
  second.show();
  w->show();
  QVERIFY(QTest::qWaitForWindowExposed(&second));
  QVERIFY(redPixels(w->grabImage()) > 2000);
}

int main(int argc, char** argv) {
  VtkWidget::setDefaultSurfaceFormat();  // before the QApplication
  QApplication app(argc, argv);
  TestVtkWidget test;
  return QTest::qExec(&test, argc, argv);
}

#include "test_vtk_widget.moc"
