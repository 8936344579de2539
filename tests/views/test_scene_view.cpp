// The 3D view renders a small synthetic scene under Xvfb (xcb/GLX, Mesa llvmpipe): points show,
// frames are reported once drawn, the mouse moves the camera, looking through a camera puts the
// eye at its centre with OpenCV's axes, and objects or hands without a pose disappear. Checks
// count pixels of colours only one layer has, so a black or unchanged image fails them.
#include <QApplication>
#include <QTemporaryDir>
#include <QtTest>
#include <cmath>
#include <random>
#include <set>

#include "scene_view.h"

using namespace hocap;
using views::SceneView;

namespace {

constexpr int kWidth = 640, kHeight = 480;

// Camera at `eye` looking at `target`, OpenCV axes (x right, y down, z forward), world Z up.
Eigen::Isometry3d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() << x, y, z;
  pose.translation() = eye;
  return pose;
}

io::TriangleMesh cube(float size) {
  io::TriangleMesh mesh;
  for (int i = 0; i < 8; ++i)
    mesh.vertices.emplace_back(size * ((i & 1) ? 0.5f : -0.5f), size * ((i & 2) ? 0.5f : -0.5f), size * ((i & 4) ? 0.5f : -0.5f));
  mesh.faces = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return mesh;
}

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(x, y, z);
  return pose;
}

struct PixelCounts {
  int red = 0, green = 0, blue = 0, yellow = 0;
  std::size_t distinct = 0;
  Eigen::Vector2d green_centroid = Eigen::Vector2d::Zero();
};

// Colours that only one thing in the scene has: red points, the green cube, the blue texture,
// the yellow hand (the frusta, axes, table box and background are excluded by hiding or by hue).
PixelCounts countPixels(const QImage& grabbed) {
  static int shot = 0;  // HOCAP_TEST_SHOTS=dir keeps every counted image, to look at failures
  if (qEnvironmentVariableIsSet("HOCAP_TEST_SHOTS"))
    grabbed.save(QStringLiteral("%1/scene_view_%2.png").arg(qEnvironmentVariable("HOCAP_TEST_SHOTS")).arg(shot++, 2, 10, QChar('0')));
  const QImage image = grabbed.convertToFormat(QImage::Format_RGB32);
  PixelCounts counts;
  std::set<QRgb> colours;
  for (int y = 0; y < image.height(); ++y) {
    const auto* row = reinterpret_cast<const QRgb*>(image.constScanLine(y));
    for (int x = 0; x < image.width(); ++x) {
      const int r = qRed(row[x]), g = qGreen(row[x]), b = qBlue(row[x]);
      colours.insert(row[x]);
      if (r > 150 && r > g + 100 && r > b + 100) ++counts.red;
      if (g > 80 && g > r + 50 && g > b + 50) {
        ++counts.green;
        counts.green_centroid += Eigen::Vector2d(x, y);
      }
      if (b > 80 && b > r + 50 && b > g + 50) ++counts.blue;
      if (r > 80 && g > 80 && std::abs(r - g) < 40 && r > b + 60) ++counts.yellow;
    }
  }
  if (counts.green > 0) counts.green_centroid /= counts.green;
  counts.distinct = colours.size();
  return counts;
}

}  // namespace

class TestSceneView : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void rendersPointsAndReportsTheFrame();
  void mouseDragMovesTheCameraAndResetRestoresIt();
  void lookThroughCameraUsesItsPoseAndAxes();
  void objectsWithoutPoseAreHidden();
  void handsWithoutVerticesAreHidden();
  void showFrameIsCheapAt100kPoints();
  void clickPicksAKeypointOnTheObject();
  void aNewSetupReplacesTheScene();
  void cleanupTestCase();

 private:
  review::SceneFrame frame(int index, bool points, bool green_posed, bool hand) const;
  void showAndWait(const review::SceneFrame& f);
  void onlyLayer(SceneView::Layer layer);

  QTemporaryDir dir_;
  review::SceneSetup setup_;
  std::unique_ptr<SceneView> view_;
};

void TestSceneView::initTestCase() {
  QVERIFY(dir_.isValid());
  const QString texture = dir_.filePath("blue.png");
  QImage blue(8, 8, QImage::Format_RGB32);
  blue.fill(QColor(0, 0, 255));
  QVERIFY(blue.save(texture));

  review::SceneCamera realsense;
  realsense.serial = "037522251142";
  realsense.width = kWidth;
  realsense.height = kHeight;
  realsense.K << 600, 0, 320, 0, 600, 240, 0, 0, 1;
  realsense.world_from_cam = lookAt({0, -0.9, 0.6}, {0, 0, 0.1});
  review::SceneCamera hololens = realsense;
  hololens.serial = "hololens_kv5h72";
  hololens.hololens = true;
  hololens.world_from_cam = lookAt({0.5, -0.5, 0.5}, {0, 0, 0});
  setup_.cameras = {realsense, hololens};

  review::SceneObject green;
  green.id = "G01_1";
  green.mesh = cube(0.12f);
  green.rgb = {0, 255, 0};
  review::SceneObject textured;
  textured.id = "G02_1";
  textured.mesh = cube(0.12f);
  for (const auto& v : textured.mesh.vertices) textured.mesh.uvs.emplace_back(v.x() > 0 ? 1.f : 0.f, v.y() > 0 ? 1.f : 0.f);
  textured.mesh.texture = texture.toStdString();
  textured.rgb = {255, 0, 255};  // must not show: the texture wins
  setup_.objects = {green, textured};

  setup_.hand_faces[0] = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}};
  setup_.hand_rgb[0] = {230, 220, 40};

  view_ = std::make_unique<SceneView>();
  view_->resize(kWidth, kHeight);
  view_->setSetup(setup_);
  view_->show();
  QVERIFY(QTest::qWaitForWindowExposed(view_.get()));
  QCOMPARE(view_->width(), kWidth);
  QCOMPARE(view_->height(), kHeight);
}

void TestSceneView::cleanupTestCase() { view_.reset(); }

review::SceneFrame TestSceneView::frame(int index, bool points, bool green_posed, bool hand) const {
  review::SceneFrame f;
  f.frame = index;
  if (points) {
    std::mt19937 rng(11);
    std::uniform_int_distribution<int> red(200, 255), dark(0, 40);
    for (int i = 0; i < 60; ++i)
      for (int j = 0; j < 50; ++j) {
        f.points.emplace_back(-0.3f + 0.01f * static_cast<float>(i), -0.25f + 0.01f * static_cast<float>(j), 0.0f);
        f.rgb.push_back({static_cast<std::uint8_t>(red(rng)), static_cast<std::uint8_t>(dark(rng)), static_cast<std::uint8_t>(dark(rng))});
      }
  }
  f.world_from_object = {green_posed ? std::optional(at(-0.15, 0, 0.22)) : std::nullopt, at(0.15, 0, 0.1)};
  if (hand) {
    const Eigen::Vector3f c(0.0f, 0.1f, 0.25f);
    f.hand_vertices[0] = {c};
    for (int k = 0; k < 5; ++k) {
      const float angle = 0.6f * static_cast<float>(k);
      f.hand_vertices[0].push_back(c + 0.08f * Eigen::Vector3f(std::cos(angle), 0.0f, std::sin(angle)));
    }
  }
  f.world_from_hololens = setup_.cameras[1].world_from_cam;
  return f;
}

void TestSceneView::showAndWait(const review::SceneFrame& f) {
  QSignalSpy rendered(view_.get(), &SceneView::frameRendered);
  view_->showFrame(f);
  QVERIFY(rendered.wait(10000));
  QCOMPARE(rendered.takeLast().at(0).toInt(), f.frame);
}

void TestSceneView::onlyLayer(SceneView::Layer shown) {
  using L = SceneView::Layer;
  for (L layer : {L::Points, L::Objects, L::Hands, L::Cameras, L::Table}) view_->setLayerVisible(layer, layer == shown);
}

void TestSceneView::rendersPointsAndReportsTheFrame() {
  view_->resetView();
  showAndWait(frame(6, false, true, false));
  const PixelCounts without_points = countPixels(view_->grabImage());

  const int rendered_before = view_->renderedFrames();
  QSignalSpy rendered(view_.get(), &SceneView::frameRendered);
  view_->showFrame(frame(7, true, true, false));
  QVERIFY(rendered.wait(10000));
  QCOMPARE(rendered.count(), 1);
  QCOMPARE(rendered.at(0).at(0).toInt(), 7);
  QCOMPARE(view_->shownFrame(), 7);
  QCOMPARE(view_->renderedFrames(), rendered_before + 1);
  QVERIFY(view_->lastRenderMs() > 0);

  const PixelCounts with_points = countPixels(view_->grabImage());
  qInfo() << "red pixels without/with points" << without_points.red << with_points.red << "distinct colours"
          << with_points.distinct << "render ms" << view_->lastRenderMs();
  QVERIFY(without_points.red < 300);  // the x axis only
  QVERIFY(with_points.red > 2000);
  QVERIFY(with_points.distinct > 500);
  QVERIFY(with_points.green > 100);  // the untextured cube
  QVERIFY(with_points.blue > 100);   // the textured cube

  view_->setLayerVisible(SceneView::Layer::Points, false);
  const PixelCounts points_hidden = countPixels(view_->grabImage());
  view_->setLayerVisible(SceneView::Layer::Points, true);
  QVERIFY(points_hidden.red < 300);
  QCOMPARE(view_->renderedFrames(), rendered_before + 1);  // grabs re-render the same frame
}

void TestSceneView::mouseDragMovesTheCameraAndResetRestoresIt() {
  view_->resetView();
  QTest::qWait(50);
  const Eigen::Vector3d home = view_->cameraPosition();
  const QPoint start(kWidth / 2, kHeight / 2);
  QTest::mousePress(view_.get(), Qt::LeftButton, {}, start);
  QTest::qWait(20);
  for (int i = 1; i <= 10; ++i) {
    QTest::mouseMove(view_.get(), start + QPoint(15 * i, 6 * i));
    QTest::qWait(20);
  }
  QTest::mouseRelease(view_.get(), Qt::LeftButton, {}, start + QPoint(150, 60));
  QTest::qWait(50);
  const Eigen::Vector3d moved = view_->cameraPosition();
  qInfo() << "camera moved by" << (moved - home).norm() << "m";
  QVERIFY((moved - home).norm() > 0.1);

  QTest::keyClick(view_.get(), Qt::Key_R);
  QTest::qWait(20);
  QVERIFY((view_->cameraPosition() - home).norm() < 1e-9);

  const auto wheel = [&](int steps) {
    for (int i = 0; i < steps; ++i) {
      QWheelEvent event(QPointF(start), view_->mapToGlobal(QPointF(start)), {}, QPoint(0, 120), Qt::NoButton,
                        Qt::NoModifier, Qt::NoScrollPhase, false);
      QApplication::sendEvent(view_.get(), &event);
    }
  };
  const double home_distance = (home - Eigen::Vector3d(0, 0, 0.395)).norm();
  wheel(3);
  const double zoomed_distance = (view_->cameraPosition() - Eigen::Vector3d(0, 0, 0.395)).norm();
  QVERIFY(zoomed_distance < home_distance - 0.05);  // forward wheel zooms in
  view_->resetView();
  QVERIFY((view_->cameraPosition() - home).norm() < 1e-9);
}

void TestSceneView::lookThroughCameraUsesItsPoseAndAxes() {
  showAndWait(frame(10, true, true, false));
  view_->lookThroughCamera(0);
  const Eigen::Vector3d eye = setup_.cameras[0].world_from_cam.translation();
  QVERIFY((view_->cameraPosition() - eye).norm() < 1e-9);

  onlyLayer(SceneView::Layer::Objects);
  const PixelCounts counts = countPixels(view_->grabImage());
  onlyLayer(SceneView::Layer::Points);
  for (auto layer : {SceneView::Layer::Objects, SceneView::Layer::Hands, SceneView::Layer::Cameras, SceneView::Layer::Table})
    view_->setLayerVisible(layer, true);
  // The green cube's centre projected with the camera's K lands where its pixels are (x right, y down).
  const Eigen::Vector3d in_cam = setup_.cameras[0].world_from_cam.inverse() * Eigen::Vector3d(-0.15, 0, 0.22);
  const Eigen::Vector3d pixel = setup_.cameras[0].K * (in_cam / in_cam.z());
  qInfo() << "green pixels" << counts.green << "centroid" << counts.green_centroid.x() << counts.green_centroid.y()
          << "projected" << pixel.x() << pixel.y();
  QVERIFY(counts.green > 500);
  QVERIFY((counts.green_centroid - pixel.head<2>()).norm() < 15);

  view_->lookThroughCamera(1);  // the HoloLens, at this frame's pose
  QVERIFY((view_->cameraPosition() - setup_.cameras[1].world_from_cam.translation()).norm() < 1e-9);
  view_->lookThroughCamera(5);  // out of range: ignored
  QVERIFY((view_->cameraPosition() - setup_.cameras[1].world_from_cam.translation()).norm() < 1e-9);
  view_->resetView();
}

// Keypoint picking: in picking mode a click (not a drag) on the green cube gives that object and
// a point on its surface in the cube's own frame; the markers sit on it and move with it.
void TestSceneView::clickPicksAKeypointOnTheObject() {
  view_->lookThroughCamera(0);
  onlyLayer(SceneView::Layer::Objects);
  showAndWait(frame(20, false, true, false));
  const PixelCounts before = countPixels(view_->grabImage());
  QVERIFY(before.green > 500);
  const QPoint centre(static_cast<int>(before.green_centroid.x()), static_cast<int>(before.green_centroid.y()));
  view_->setPicking(true);
  QSignalSpy picked(view_.get(), &SceneView::objectPicked);
  QTest::mouseClick(view_.get(), Qt::LeftButton, {}, centre);
  QCOMPARE(picked.count(), 1);
  QCOMPARE(picked.front().at(0).toInt(), 0);
  const auto p = picked.front().at(1).value<Eigen::Vector3d>();
  qInfo("picked (%.4f, %.4f, %.4f) in the cube's frame", p.x(), p.y(), p.z());
  QVERIFY2(std::abs(p.cwiseAbs().maxCoeff() - 0.06) < 1e-3, "on a face of the 12 cm cube");
  // Nothing is picked off the objects, by a drag that ends on the cube, or with picking off.
  QTest::mouseClick(view_.get(), Qt::LeftButton, {}, QPoint(3, 3));
  const QPoint end = centre + QPoint(8, 0);
  QTest::mousePress(view_.get(), Qt::LeftButton, {}, centre);
  QMouseEvent move(QEvent::MouseMove, QPointF(end), view_->mapToGlobal(QPointF(end)), Qt::NoButton, Qt::LeftButton, {});
  QCoreApplication::sendEvent(view_.get(), &move);
  QTest::mouseRelease(view_.get(), Qt::LeftButton, {}, end);
  QCOMPARE(picked.count(), 1);
  view_->lookThroughCamera(0);  // the drag turned the view
  QVERIFY(view_->pickObject(QPointF(centre)).has_value());  // still on the cube
  view_->setPicking(false);
  QTest::mouseClick(view_.get(), Qt::LeftButton, {}, centre);
  QCOMPARE(picked.count(), 1);
  view_->lookThroughCamera(0);

  // The markers: red spheres on the cube's corners, following its pose.
  std::vector<Eigen::Vector3d> corners;
  for (const auto& v : setup_.objects[0].mesh.vertices) corners.push_back(v.cast<double>());
  view_->setObjectMarkers(0, corners);
  showAndWait(frame(21, false, true, false));
  QVERIFY(countPixels(view_->grabImage()).red > 50);
  view_->setObjectMarkers(-1, {});
  showAndWait(frame(22, false, true, false));
  QCOMPARE(countPixels(view_->grabImage()).red, 0);
  view_->setPicking(false);
  for (auto layer : {SceneView::Layer::Points, SceneView::Layer::Objects, SceneView::Layer::Hands, SceneView::Layer::Cameras,
                     SceneView::Layer::Table})
    view_->setLayerVisible(layer, true);
  view_->resetView();
}

void TestSceneView::objectsWithoutPoseAreHidden() {
  view_->lookThroughCamera(0);
  onlyLayer(SceneView::Layer::Objects);
  showAndWait(frame(8, true, true, false));
  const PixelCounts posed = countPixels(view_->grabImage());
  showAndWait(frame(9, true, false, false));
  const PixelCounts unposed = countPixels(view_->grabImage());
  qInfo() << "green/blue pixels posed" << posed.green << posed.blue << "green unposed" << unposed.green << unposed.blue;
  QVERIFY(posed.green > 500);
  QVERIFY(posed.blue > 500);
  QVERIFY(unposed.green < 5);
  QVERIFY(unposed.blue > 500);  // the other object keeps its pose
  QCOMPARE(posed.red + unposed.red, 0);  // points layer hidden
  showAndWait(frame(11, true, true, false));
  QVERIFY(countPixels(view_->grabImage()).green > 500);  // back when the pose returns
  view_->setLayerVisible(SceneView::Layer::Objects, false);
  QVERIFY(countPixels(view_->grabImage()).green < 5);
  for (auto layer : {SceneView::Layer::Points, SceneView::Layer::Objects, SceneView::Layer::Hands, SceneView::Layer::Cameras,
                     SceneView::Layer::Table})
    view_->setLayerVisible(layer, true);
  view_->resetView();
}

void TestSceneView::handsWithoutVerticesAreHidden() {
  view_->lookThroughCamera(0);
  onlyLayer(SceneView::Layer::Hands);
  showAndWait(frame(12, false, true, true));
  const PixelCounts with_hand = countPixels(view_->grabImage());
  showAndWait(frame(13, false, true, false));
  const PixelCounts without_hand = countPixels(view_->grabImage());
  qInfo() << "yellow pixels with/without hand" << with_hand.yellow << without_hand.yellow;
  QVERIFY(with_hand.yellow > 300);
  QVERIFY(without_hand.yellow < 5);
  for (auto layer : {SceneView::Layer::Points, SceneView::Layer::Objects, SceneView::Layer::Cameras, SceneView::Layer::Table})
    view_->setLayerVisible(layer, true);
  view_->resetView();
}

// showFrame only refills arrays: well under a playback frame even at 100k points; the render
// itself is what llvmpipe limits (stack-notes.md: 6-9 fps at 100k points).
void TestSceneView::showFrameIsCheapAt100kPoints() {
  review::SceneFrame big = frame(20, false, true, true);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> x(-0.5f, 0.5f), y(-0.3f, 0.3f), z(0.0f, 0.4f);
  for (int i = 0; i < 100000; ++i) {
    big.points.emplace_back(x(rng), y(rng), z(rng));
    big.rgb.push_back({static_cast<std::uint8_t>(i % 256), 90, 200});
  }
  QElapsedTimer timer;
  double slowest_ms = 0;
  for (int k = 0; k < 5; ++k) {
    big.frame = 20 + k;
    big.points.resize(big.points.size() - static_cast<std::size_t>(k));  // a different size each frame
    big.rgb.resize(big.points.size());
    timer.start();
    view_->showFrame(big);
    slowest_ms = std::max(slowest_ms, static_cast<double>(timer.nsecsElapsed()) / 1e6);
    QSignalSpy rendered(view_.get(), &SceneView::frameRendered);
    QVERIFY(rendered.wait(10000));
    QCOMPARE(rendered.takeLast().at(0).toInt(), big.frame);
  }
  qInfo() << "100k points: slowest showFrame" << slowest_ms << "ms, last render" << view_->lastRenderMs() << "ms";
  QVERIFY(slowest_ms < 40);
  QVERIFY(view_->lastRenderMs() > 0);
}

// Opening another sequence after rendering: the old actors' GL resources are released and the
// new ones draw; the new setup starts with no frame shown.
void TestSceneView::aNewSetupReplacesTheScene() {
  review::SceneSetup other = setup_;
  other.objects.resize(1);
  other.objects[0].rgb = {255, 0, 0};
  view_->setSetup(other);
  QCOMPARE(view_->shownFrame(), -1);
  view_->lookThroughCamera(0);
  onlyLayer(SceneView::Layer::Objects);
  showAndWait(frame(30, false, true, false));
  const PixelCounts counts = countPixels(view_->grabImage());
  qInfo() << "after the new setup: red" << counts.red << "green" << counts.green << "blue" << counts.blue;
  QVERIFY(counts.red > 500);  // the one object, now red
  QCOMPARE(counts.green + counts.blue, 0);
  view_->setSetup(setup_);
  for (auto layer : {SceneView::Layer::Points, SceneView::Layer::Hands, SceneView::Layer::Cameras, SceneView::Layer::Table})
    view_->setLayerVisible(layer, true);
}

int main(int argc, char** argv) {
  SceneView::setDefaultSurfaceFormat();  // before the QApplication
  QApplication app(argc, argv);
  TestSceneView test;
  return QTest::qExec(&test, argc, argv);
}

#include "test_scene_view.moc"
