// The review window on a real annotated sequence (every pipeline stage run on the synthetic
// recording) under Xvfb: nine feeds with overlays, stepping moves every feed and the 3D view,
// a drag turns the 3D camera, broken views open and say what is broken, --screenshot writes a
// picture with content, and no Qt5 library is in the process.
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QSettings>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QtTest>
#include <filesystem>
#include <set>

#include "camera_grid.h"
#include "camera_tile.h"
#include "main_window.h"
#include "scene_view.h"
#include "test_support.h"
#include "timeline.h"

namespace fs = std::filesystem;
using hocap::studio::MainWindow;

namespace {

QString annotatedSequence() { return hocap::test::qs(hocap::test::sequenceIn(fs::path(HOCAP_TEST_DATA) / "annotated_a")); }

// hocap-studio as a user starts it, with settings of its own under `tmp`.
void startStudio(QProcess& p, const QTemporaryDir& tmp, const QStringList& args, const QString& demoDir = {}) {
  auto env = QProcessEnvironment::systemEnvironment();
  env.insert("XDG_CONFIG_HOME", tmp.filePath("config"));
  if (!demoDir.isEmpty()) env.insert("HOCAP_DEMO_DIR", demoDir);
  p.setProcessEnvironment(env);
  p.start(QStringLiteral(HOCAP_STUDIO), args);
}

// Distinct colours on a coarse sample: a blank or uniform tile has one or two.
int distinctColours(const QImage& image) {
  std::set<QRgb> colours;
  for (int y = 0; y < image.height(); y += 4)
    for (int x = 0; x < image.width(); x += 4) colours.insert(image.pixel(x, y) & 0xF0F0F0u);
  return static_cast<int>(colours.size());
}

int differingPixels(const QImage& a, const QImage& b) {
  if (a.size() != b.size()) return a.width() * a.height();
  int n = 0;
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) n += a.pixel(x, y) != b.pixel(x, y);
  return n;
}

bool openAndWait(MainWindow& w, const QString& seq) {
  w.show();
  w.openSequence(seq);
  return QTest::qWaitFor([&] { return w.currentFrame() == 0; }, 60000);
}

}  // namespace

class TestStudioWindow : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void opensWithNineFeedsAndOverlays();
  void steppingMovesEveryFeedAndThe3DView();
  void dragTurnsThe3DCamera();
  void keysEnlargeAndPlay();
  void brokenViewsOpenAndSayWhatIsBroken();
  void screenshotHasTheWindow();
  void demoOpensFromItsCache();
  void benchmarkPlaybackPrintsItsFigures();
  void noQt5InTheProcess();

 private:
  QString seq_;
};

void TestStudioWindow::initTestCase() {
  QStandardPaths::setTestModeEnabled(true);  // QSettings away from the user's
  QSettings().clear();                        // and not what an earlier run left
  seq_ = annotatedSequence();
  QVERIFY2(!seq_.isEmpty(), "fixture annotated_a missing");
}

void TestStudioWindow::opensWithNineFeedsAndOverlays() {
  MainWindow w;
  QVERIFY(openAndWait(w, seq_));
  QCOMPARE(w.grid()->tileCount(), 9);
  for (int v = 0; v < 9; ++v) {
    const auto* t = w.grid()->tile(v);
    QVERIFY2(!t->image().isNull(), qPrintable(QStringLiteral("feed %1 is blank").arg(v)));
    QVERIFY2(t->error().isEmpty(), qPrintable(t->error()));
    QVERIFY2(distinctColours(t->image()) > 40, qPrintable(QStringLiteral("feed %1 looks blank").arg(v)));
  }
  QVERIFY(w.timeline()->trackRowCount() > 0);
  // The overlays are drawn: switching masks and keypoints off changes the RealSense feeds.
  QCOMPARE(w.layers(), hocap::review::kMasks | hocap::review::kKeypoints | hocap::review::kMeshes);
  const QImage with = w.grid()->tile(0)->image();
  w.setLayers(0);
  QVERIFY(QTest::qWaitFor([&] { return w.grid()->tile(0)->image() != with && w.currentFrame() == 0; }, 20000));
  QVERIFY(differingPixels(with, w.grid()->tile(0)->image()) > 500);
  w.setLayers(hocap::review::kMasks | hocap::review::kKeypoints | hocap::review::kMeshes);
}

void TestStudioWindow::steppingMovesEveryFeedAndThe3DView() {
  MainWindow w;
  QVERIFY(openAndWait(w, seq_));
  QVERIFY(QTest::qWaitFor([&] { return w.scene()->shownFrame() == 0; }, 30000));
  std::vector<QImage> before;
  for (int v = 0; v < 9; ++v) before.push_back(w.grid()->tile(v)->image());
  const QImage sceneBefore = w.scene()->grabImage();
  w.stepBy(10);
  QVERIFY(QTest::qWaitFor([&] { return w.currentFrame() == 10; }, 20000));
  for (int v = 0; v < 9; ++v) {
    QCOMPARE(w.grid()->tile(v)->shownFrame(), 10);
    QVERIFY2(differingPixels(before[static_cast<std::size_t>(v)], w.grid()->tile(v)->image()) > 200,
             qPrintable(QStringLiteral("feed %1 did not change").arg(v)));
  }
  QVERIFY(QTest::qWaitFor([&] { return w.scene()->shownFrame() == 10; }, 30000));
  QVERIFY(differingPixels(sceneBefore, w.scene()->grabImage()) > 200);
  w.stepBy(-3);
  QVERIFY(QTest::qWaitFor([&] { return w.currentFrame() == 7 && w.timeline()->frame() == 7; }, 20000));
}

void TestStudioWindow::dragTurnsThe3DCamera() {
  MainWindow w;
  QVERIFY(openAndWait(w, seq_));
  auto* view = w.scene();
  QVERIFY(QTest::qWaitFor([&] { return view->shownFrame() == 0; }, 30000));
  const Eigen::Vector3d before = view->cameraPosition();
  const QPoint c = view->rect().center();
  QTest::mousePress(view, Qt::LeftButton, {}, c);
  for (int i = 1; i <= 10; ++i) {
    QMouseEvent move(QEvent::MouseMove, QPointF(c + QPoint(12 * i, 4 * i)), view->mapToGlobal(QPointF(c + QPoint(12 * i, 4 * i))),
                     Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(view, &move);
    QTest::qWait(10);
  }
  QTest::mouseRelease(view, Qt::LeftButton, {}, c + QPoint(120, 40));
  QVERIFY2((view->cameraPosition() - before).norm() > 0.05, "the drag did not move the 3D camera");
  view->resetView();
  QVERIFY((view->cameraPosition() - before).norm() < 1e-6);
}

void TestStudioWindow::keysEnlargeAndPlay() {
  MainWindow w;
  QVERIFY(openAndWait(w, seq_));
  w.activateWindow();
  QVERIFY(QTest::qWaitForWindowActive(&w));
  QTest::keyClick(&w, Qt::Key_3);
  QCOMPARE(w.grid()->enlarged(), 2);
  QVERIFY(w.grid()->tile(2)->isVisible());
  QVERIFY(!w.grid()->tile(0)->isVisible());
  w.timeline()->setRange(3, 9);
  QTest::keyClick(&w, Qt::Key_Escape);  // one thing at a time: the enlarged feed first...
  QCOMPARE(w.grid()->enlarged(), -1);
  QVERIFY(w.timeline()->hasRange());
  QTest::keyClick(&w, Qt::Key_Escape);  // ...then the range
  QVERIFY(!w.timeline()->hasRange());
  QTest::keyClick(&w, Qt::Key_Right, Qt::ShiftModifier);
  QVERIFY(QTest::qWaitFor([&] { return w.currentFrame() == 10; }, 20000));
  QTest::keyClick(&w, Qt::Key_Space);
  QVERIFY(w.isPlaying());
  QVERIFY(QTest::qWaitFor([&] { return w.currentFrame() >= 14; }, 20000));
  QTest::keyClick(&w, Qt::Key_Space);
  QVERIFY(!w.isPlaying());
  QTest::keyClick(&w, Qt::Key_End);
  QVERIFY(QTest::qWaitFor([&] { return w.currentFrame() == w.numFrames() - 1; }, 20000));
  QTest::keyClick(&w, Qt::Key_Home);
  QVERIFY(QTest::qWaitFor([&] { return w.currentFrame() == 0; }, 20000));
}

void TestStudioWindow::brokenViewsOpenAndSayWhatIsBroken() {
  QTemporaryDir tmp;
  const fs::path src = seq_.toStdString();
  const fs::path root = fs::path(tmp.path().toStdString()) / "root";
  // The dataset root (calibration, models) and the sequence, then two views broken.
  fs::copy(src.parent_path().parent_path(), root, fs::copy_options::recursive);
  const fs::path seq = root / src.parent_path().filename() / src.filename();
  fs::remove_all(seq / "043422252387");
  {
    const fs::path jpg = seq / "037522251142" / "color_000000.jpg";
    const auto size = fs::file_size(jpg);
    fs::resize_file(jpg, size / 2);
  }
  MainWindow w;
  QVERIFY(openAndWait(w, QString::fromStdString(seq.string())));
  QCOMPARE(w.grid()->tileCount(), 9);
  int fine = 0;
  for (int v = 0; v < 9; ++v) fine += w.grid()->tile(v)->error().isEmpty() && !w.grid()->tile(v)->image().isNull();
  QCOMPARE(fine, 7);
  QVERIFY2(w.grid()->tile(1)->error().contains("043422252387/ is missing"), qPrintable(w.grid()->tile(1)->error()));
  QVERIFY2(w.grid()->tile(2)->error().contains("truncated"), qPrintable(w.grid()->tile(2)->error()));
  bool folderReported = false;
  for (const auto& p : w.problems()) folderReported |= p.file.find("043422252387") != std::string::npos;
  QVERIFY(folderReported);
  // The truncated image is only frame 0's: the next frame of that view shows.
  w.stepBy(1);
  QVERIFY(QTest::qWaitFor([&] { return w.currentFrame() == 1; }, 20000));
  QVERIFY(w.grid()->tile(2)->error().isEmpty());
}

void TestStudioWindow::screenshotHasTheWindow() {
  QTemporaryDir tmp;
  const QString png = tmp.filePath("shot.png");
  QProcess p;
  p.setProcessChannelMode(QProcess::ForwardedChannels);
  startStudio(p, tmp, {seq_, QStringLiteral("--screenshot"), png});
  QVERIFY(p.waitForFinished(180000));
  QCOMPARE(p.exitCode(), 0);
  QImage shot(png);
  QVERIFY(!shot.isNull());
  QVERIFY(shot.width() >= 800 && shot.height() >= 600);
  // The grid on the left, the 3D view on the right, the timeline below: all with content.
  const QImage grid = shot.copy(0, shot.height() / 10, shot.width() / 2, shot.height() / 2);
  const QImage scene = shot.copy(shot.width() * 2 / 3, shot.height() / 10, shot.width() / 3, shot.height() / 2);
  QVERIFY(distinctColours(grid) > 100);
  QVERIFY(distinctColours(scene) > 20);
  QCOMPARE(QProcess::execute(QStringLiteral(HOCAP_STUDIO), {QStringLiteral("/no/such/folder"), QStringLiteral("--screenshot"), png}), 2);
}

// --demo opens the cached demo without making it again (the cache here: the annotated fixture).
void TestStudioWindow::demoOpensFromItsCache() {
  QTemporaryDir tmp;
  const QString png = tmp.filePath("demo.png");
  QProcess p;
  p.setProcessChannelMode(QProcess::ForwardedChannels);
  const auto before = fs::last_write_time(fs::path(seq_.toStdString()) / "meta.yaml");
  startStudio(p, tmp, {QStringLiteral("--demo"), QStringLiteral("--screenshot"), png}, hocap::test::qs(fs::path(HOCAP_TEST_DATA) / "annotated_a"));
  QVERIFY(p.waitForFinished(180000));
  QCOMPARE(p.exitCode(), 0);
  QVERIFY(!QImage(png).isNull());
  QVERIFY(fs::last_write_time(fs::path(seq_.toStdString()) / "meta.yaml") == before);
}

// The playback benchmark runs its phases to the end and prints figures a user can read and
// JSON in the bench shape (the figures themselves are the benchmark's, not this test's).
void TestStudioWindow::benchmarkPlaybackPrintsItsFigures() {
  QTemporaryDir tmp;
  QProcess p;
  startStudio(p, tmp, {seq_, QStringLiteral("--benchmark-playback"), QStringLiteral("--benchmark-frames"), QStringLiteral("30"), QStringLiteral("--json")});
  QVERIFY(p.waitForFinished(300000));
  const QByteArray out = p.readAllStandardOutput();
  const QString text = QString::fromUtf8(p.readAllStandardError());
  QVERIFY2(p.exitCode() == 0, qPrintable(text));
  // The words on stderr, stdout one JSON document (the --json contract).
  QVERIFY2(text.contains("paced at 30 fps") && text.contains("random jump") && text.contains("3D view alone"), qPrintable(text));
  QJsonParseError error;
  const auto json = QJsonDocument::fromJson(out, &error);
  QVERIFY2(error.error == QJsonParseError::NoError, qPrintable(error.errorString() + ": " + QString::fromUtf8(out)));
  const auto list = json.object().value("benchmarks").toArray();
  QCOMPARE(list.size(), 4);
  for (const auto& b : list) QVERIFY2(b.toObject().value("ours").toDouble() > 0, qPrintable(b.toObject().value("name").toString()));
}

void TestStudioWindow::noQt5InTheProcess() {
  QFile maps(QStringLiteral("/proc/self/maps"));
  QVERIFY(maps.open(QIODevice::ReadOnly));
  const QByteArray all = maps.readAll();
  QVERIFY(all.contains("libQt6Core"));
  QVERIFY(all.contains("libvtkRenderingOpenGL2"));
  QVERIFY2(!all.contains("libQt5"), "a Qt5 library is loaded");
}

int main(int argc, char** argv) {
  hocap::views::SceneView::setDefaultSurfaceFormat();
  QApplication app(argc, argv);
  TestStudioWindow t;
  return QTest::qExec(&t, argc, argv);
}

#include "test_studio_window.moc"
