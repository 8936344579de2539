// The annotation story end to end in the window, under Xvfb, driven by simulated clicks on a
// synthetic recording whose detectors fail in a stretch (`hocap synth --bad-stretch`): two
// prompt clicks on each of two objects with the mask previewed at once, run all, the bad stretch
// selected on the timeline and re-run with stronger smoothing (its error drops, every other
// frame is untouched, the GUI's results equal `hocap run` with the same prompts and
// parameters), a hand joint dragged to where it is and held while hand-fit runs again, undo and
// redo, and a kill in the middle of a run that loses nothing. Each step leaves a screenshot in
// test-data/story/.
#include <QProcess>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QtTest>
#include <csignal>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "annotation_controller.h"
#include "camera_grid.h"
#include "camera_tile.h"
#include "io/annotation_files.h"
#include "io/image_io.h"
#include "io/npy.h"
#include "io/sequence.h"
#include "main_window.h"
#include "pipeline_panel.h"
#include "test_support.h"
#include "timeline.h"

namespace fs = std::filesystem;
using namespace hocap;
using studio::AnnotationController;
using studio::MainWindow;

namespace {

// The fixture (tests/CMakeLists.txt): 40 frames, 2 objects, detectors failing in 20..27,
// without SAM2 masks or prompts, so the prompts clicked here drive the segmentation.
constexpr int kBadBegin = 20, kBadEnd = 28;
// The re-run of the stretch: the hands' triangulated tracks smoothed much harder (the spline's
// smoothing 20 -> 2000, its noise 2 -> 10 mm), then hand-fit again. Measured on the 60-frame
// bad-stretch recording: the right hand's joint error there 56 -> 34 mm.
constexpr double kStrongSmoothing = 2000, kNoise = 0.01;
const QStringList kRerunStages{"hand-triangulate", "hand-fit"};

fs::path storyDir() { return fs::path(HOCAP_TEST_DATA) / "story"; }

// After a run the window reads the sequence again: the picture waits until every feed shows.
void screenshot(MainWindow& w, const QString& name) {
  fs::create_directories(storyDir());
  // A picture of a window still loading is still a picture: the steps' own checks decide.
  (void)QTest::qWaitFor([&] {
    if (w.currentFrame() < 0) return false;
    for (int v = 0; v < w.grid()->tileCount(); ++v)
      if (w.grid()->tile(v)->image().isNull()) return false;
    return true;
  }, 20000);
  QTest::qWait(300);  // the 3D view's frame lands a moment after the grid's
  w.grab().save(test::qs(storyDir() / (name.toStdString() + ".png")));
}

// Two points well inside an object's ground-truth mask: the pixel farthest from its border,
// and the farthest-from-border pixel at least a third of the object's size away from it.
std::vector<cv::Point> interiorPoints(const cv::Mat& mask) {
  cv::Mat dist;
  cv::distanceTransform(mask, dist, cv::DIST_L2, 5);
  cv::Point a;
  double r;
  cv::minMaxLoc(dist, nullptr, &r, nullptr, &a);
  const cv::Rect box = cv::boundingRect(mask);
  const double away = std::max(box.width, box.height) / 3.0;
  cv::Mat far = dist.clone();
  cv::circle(far, a, static_cast<int>(away), cv::Scalar(0), cv::FILLED);
  cv::Point b;
  cv::minMaxLoc(far, nullptr, nullptr, nullptr, &b);
  return {a, b};
}

double iou(const cv::Mat& a, const cv::Mat& b) {
  const int inter = cv::countNonZero(a & b), uni = cv::countNonZero(a | b);
  return uni ? double(inter) / uni : 0;
}


// One hand's joint error (mm) at a frame, per joint (NaN where either side is missing).
std::array<double, 21> jointErrors(const fs::path& seq, const fs::path& joints, int side, int frame, int N) {
  const auto est = io::readNpy(joints).values<float>();
  const auto gt = io::readNpy(seq / "ground_truth/hand_joints_3d.npy").values<float>();
  std::array<double, 21> out;
  for (int j = 0; j < 21; ++j) {
    const std::size_t i = ((static_cast<std::size_t>(side) * N + frame) * 21 + j) * 3;
    out[static_cast<std::size_t>(j)] = gt[i] == -1.f || est[i] == -1.f
                                           ? std::nan("")
                                           : std::sqrt(std::pow(est[i] - gt[i], 2) + std::pow(est[i + 1] - gt[i + 1], 2) + std::pow(est[i + 2] - gt[i + 2], 2)) * 1000;
  }
  return out;
}

// A hand's mean joint error (mm) over frames [b, e).
double handError(const fs::path& seq, const fs::path& joints, int side, int b, int e, int N) {
  double sum = 0;
  int n = 0;
  for (int f = b; f < e; ++f)
    for (double d : jointErrors(seq, joints, side, f, N))
      if (!std::isnan(d)) sum += d, ++n;
  return n ? sum / n : 0;
}

std::string bytesOf(const fs::path& p) { return test::readText(p); }

bool waitForRun(MainWindow& w, int timeoutMs) {
  QSignalSpy finished(w.pipelinePanel(), &views::PipelinePanel::jobFinished);
  QSignalSpy reloaded(&w, &MainWindow::sequenceReloaded);
  if (!finished.wait(timeoutMs)) return false;
  if (!finished.front().at(0).toBool()) return false;
  return reloaded.count() > 0 || reloaded.wait(60000);
}

}  // namespace

class TestAnnotationStory : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void promptsOnTwoObjects();
  void runAll();
  void rerunTheBadStretch();
  void guiResultsEqualTheCommandLine();
  void manualHandFixIsHeld();
  void undoAndRedo();
  void brushAndEraseAMask();
  void killInTheMiddleOfARunLosesNothing();
  void cleanupTestCase();

 private:
  void paintAndErase();
  std::unique_ptr<MainWindow> w_;
  fs::path root_, seq_;
  int N_ = 0, K_ = 0;
  std::string serialForPrompts_[2];
  fs::path objectPoses() const { return seq_ / "processed/object_pose_solver/poses_o.npy"; }
  fs::path handJoints() const { return seq_ / "processed/hand_pose_solver/joints_3d.npy"; }
  double stretchErrorBefore_ = 0;
  std::string posesAfterRerun_, beforeFix_, afterFix_;
};

void TestAnnotationStory::initTestCase() {
  QStandardPaths::setTestModeEnabled(true);
  QSettings().clear();
  fs::remove_all(storyDir());
  root_ = test::copyTree(fs::path(HOCAP_TEST_DATA) / "story_a", fs::path(HOCAP_TEST_DATA) / "story_run");
  seq_ = test::sequenceIn(root_);
  const auto load = io::loadSequence(seq_);
  QVERIFY(load.sequence);
  N_ = load.sequence->numFrames();
  K_ = static_cast<int>(load.sequence->objects.size());
  QCOMPARE(K_, 2);
  QVERIFY(!fs::exists(seq_ / "processed/studio/prompts.json"));
  w_ = std::make_unique<MainWindow>(nullptr, false);
  w_->show();
  w_->activateWindow();
  QVERIFY(QTest::qWaitForWindowActive(w_.get()));
  w_->openSequence(test::qs(seq_));
  QVERIFY(QTest::qWaitFor([&] { return w_->currentFrame() == 0; }, 60000));
  screenshot(*w_, "00_opened");
}

void TestAnnotationStory::promptsOnTwoObjects() {
  auto& w = *w_;
  auto* a = w.annotation();
  QTest::keyClick(&w, Qt::Key_P);
  QCOMPARE(a->mode(), AnnotationController::Mode::Prompt);
  const auto load = io::loadSequence(seq_);
  const auto& seq = *load.sequence;
  for (int k = 0; k < K_; ++k) {
    // The view where the object shows most, as an annotator would choose.
    int best = 0, bestPixels = -1;
    for (int v = 0; v < static_cast<int>(seq.realsense.size()); ++v) {
      const cv::Mat gt = io::readMaskImage(seq_ / "ground_truth/masks" / seq.realsense[static_cast<std::size_t>(v)].serial / "mask_000000.png");
      const int n = cv::countNonZero(gt == k + 1);
      if (n > bestPixels) best = v, bestPixels = n;
    }
    const auto& cam = seq.realsense[static_cast<std::size_t>(best)];
    serialForPrompts_[k] = cam.serial;
    const cv::Mat gt = io::readMaskImage(seq_ / "ground_truth/masks" / cam.serial / "mask_000000.png") == k + 1;
    a->setObject(k);
    auto* tile = w.grid()->tile(best);
    for (const auto& p : interiorPoints(gt)) {
      const QPointF at = tile->toWidget(QPointF((p.x + 0.5) / cam.width, (p.y + 0.5) / cam.height));
      QTest::mouseClick(tile, Qt::LeftButton, Qt::NoModifier, at.toPoint());
    }
    // A stray negative click, then double-clicked away again: moving and removing work.
    const QPoint stray = tile->toWidget(QPointF(0.05, 0.05)).toPoint();
    QTest::mouseClick(tile, Qt::RightButton, Qt::NoModifier, stray);
    QCOMPARE(a->session()->prompts().entry(seq.objects[static_cast<std::size_t>(k)].id, cam.serial, 0)->points.size(), std::size_t(3));
    QTest::mouseDClick(tile, Qt::LeftButton, Qt::NoModifier, stray);
    QVERIFY(QTest::qWaitFor([&] { return !a->previewPending(); }, 60000));
    const auto* e = a->session()->prompts().entry(seq.objects[static_cast<std::size_t>(k)].id, cam.serial, 0);
    QVERIFY(e);
    QCOMPARE(e->points.size(), std::size_t(2));
    QVERIFY(e->points[0].positive && e->points[1].positive);
    // The mask at once: in the clicked view, and carried into another one.
    const auto& preview = a->preview();
    QCOMPARE(preview.frame, 0);
    const double here = iou(preview.labels[static_cast<std::size_t>(best)] == k + 1, gt);
    QVERIFY2(here > 0.6, qPrintable(QStringLiteral("object %1 preview IoU %2 in the clicked view").arg(k).arg(here)));
    double carried = 0;
    for (int v = 0; v < static_cast<int>(seq.realsense.size()); ++v)
      if (v != best && !preview.labels[static_cast<std::size_t>(v)].empty())
        carried = std::max(carried, iou(preview.labels[static_cast<std::size_t>(v)] == k + 1,
                                        io::readMaskImage(seq_ / "ground_truth/masks" / seq.realsense[static_cast<std::size_t>(v)].serial / "mask_000000.png") == k + 1));
    QVERIFY2(carried > 0.5, qPrintable(QStringLiteral("object %1 carried preview IoU %2").arg(k).arg(carried)));
    // ... and drawn: the mask over the clicked feed, the carried clicks in the others.
    QVERIFY(!tile->overlay().isNull());
    int carriedMarkers = 0;
    for (int v = 0; v < static_cast<int>(seq.realsense.size()); ++v)
      for (const auto& m : w.grid()->tile(v)->markers()) carriedMarkers += m.kind == views::TileMarker::Carried;
    QVERIFY2(carriedMarkers >= 4, qPrintable(QStringLiteral("%1 carried clicks drawn").arg(carriedMarkers)));
    screenshot(w, QStringLiteral("01_prompts_object_%1").arg(k));
  }
  // prompts.json in the contracts' shape: 2 positive clicks per object in frame 0.
  const auto j = nlohmann::json::parse(test::readText(seq_ / "processed/studio/prompts.json"));
  for (int k = 0; k < K_; ++k) {
    const auto& list = j["objects"][seq.objects[static_cast<std::size_t>(k)].id];
    QCOMPARE(list.size(), std::size_t(1));
    QCOMPARE(list[0]["frame"].get<int>(), 0);
    QCOMPARE(list[0]["points"].size(), std::size_t(2));
    QCOMPARE(list[0]["points"][0][2].get<int>(), 1);
  }
  // Undo brings the stray click back (the last step removed it), redo removes it again.
  QTest::keyClick(&w, Qt::Key_Z, Qt::ControlModifier);
  QCOMPARE(a->session()->prompts().pointCount(), 5);
  QTest::keyClick(&w, Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
  QCOMPARE(a->session()->prompts().pointCount(), 4);
}

void TestAnnotationStory::runAll() {
  auto& w = *w_;
  QTest::keyClick(&w, Qt::Key_V);
  QTest::keyClick(&w, Qt::Key_F4);  // the pipeline dock
  QVERIFY(w.pipelinePanel()->isVisible());
  w.pipelinePanel()->runAll();
  QVERIFY(QTest::qWaitFor([&] { return w.pipelinePanel()->isRunning(); }, 5000));
  screenshot(w, "02_running");
  QVERIFY(waitForRun(w, 1200000));
  QVERIFY(fs::exists(objectPoses()));
  QVERIFY(fs::exists(seq_ / "processed/segmentation/studio"));
  screenshot(w, "03_run_all_done");
}

void TestAnnotationStory::rerunTheBadStretch() {
  auto& w = *w_;
  stretchErrorBefore_ = handError(seq_, handJoints(), 0, kBadBegin, kBadEnd, N_);
  const double restBefore = handError(seq_, handJoints(), 0, 0, kBadBegin, N_);
  QVERIFY2(stretchErrorBefore_ > 3 * restBefore, qPrintable(QStringLiteral("the stretch %1 mm, elsewhere %2 mm").arg(stretchErrorBefore_).arg(restBefore)));
  const std::string before = bytesOf(handJoints());
  // Drag across the stretch on the timeline, as a reviewer selects it.
  auto* strips = w.timeline()->stripArea();
  const QRect r = w.timeline()->framesRect();
  auto xOf = [&](double f) { return r.left() + static_cast<int>(f * r.width() / N_); };
  const int y = r.top() + std::min(40, r.height() / 2);
  QTest::mousePress(strips, Qt::LeftButton, Qt::NoModifier, QPoint(xOf(kBadBegin + 0.5), y));
  QTest::mouseMove(strips, QPoint(xOf((kBadBegin + kBadEnd) / 2.0), y));
  QTest::mouseMove(strips, QPoint(xOf(kBadEnd - 0.5), y));
  QTest::mouseRelease(strips, Qt::LeftButton, Qt::NoModifier, QPoint(xOf(kBadEnd - 0.5), y));
  QCOMPARE(w.selection(), std::make_pair(kBadBegin, kBadEnd));
  auto* panel = w.pipelinePanel();
  for (const auto& s : panel->checkedStages()) panel->setStageChecked(s, false);
  for (const auto& s : kRerunStages) panel->setStageChecked(s.toStdString(), true);
  panel->setParam("hand-triangulate", "smoothing", kStrongSmoothing);
  panel->setParam("hand-triangulate", "noise_m", kNoise);
  screenshot(w, "04_stretch_selected");
  panel->runOnRange();
  QVERIFY(waitForRun(w, 600000));
  const double after = handError(seq_, handJoints(), 0, kBadBegin, kBadEnd, N_);
  QVERIFY2(after < 0.8 * stretchErrorBefore_, qPrintable(QStringLiteral("stretch error %1 mm -> %2 mm").arg(stretchErrorBefore_).arg(after)));
  QCOMPARE(handError(seq_, handJoints(), 0, 0, kBadBegin, N_), restBefore);
  // Every frame outside the range byte for byte as it was: joints_3d is (2, N, 21, 3) float32.
  const std::string now = bytesOf(handJoints());
  QCOMPARE(now.size(), before.size());
  const std::size_t frameBytes = 21 * 3 * 4, header = now.size() - 2 * static_cast<std::size_t>(N_) * frameBytes;
  for (int s = 0; s < 2; ++s)
    for (int f = 0; f < N_; ++f) {
      if (f >= kBadBegin && f < kBadEnd) continue;
      const std::size_t at = header + (static_cast<std::size_t>(s) * N_ + f) * frameBytes;
      QVERIFY2(now.compare(at, frameBytes, before, at, frameBytes) == 0, qPrintable(QStringLiteral("hand %1 frame %2 changed").arg(s).arg(f)));
    }
  QVERIFY(w.timeline()->hasComparison());  // before and after on the quality track
  posesAfterRerun_ = now;
  screenshot(w, "05_stretch_rerun");
  qInfo("bad stretch %d:%d right-hand joint error %.1f mm -> %.1f mm (elsewhere %.1f mm)", kBadBegin, kBadEnd, stretchErrorBefore_, after, restBefore);
}

void TestAnnotationStory::guiResultsEqualTheCommandLine() {
  // The same prompts and parameters through `hocap run`, on a fresh copy of the recording.
  const fs::path cliRoot = test::copyTree(fs::path(HOCAP_TEST_DATA) / "story_a", fs::path(HOCAP_TEST_DATA) / "story_cli");
  const fs::path cliSeq = test::sequenceIn(cliRoot);
  fs::create_directories(cliSeq / "processed/studio");
  fs::copy_file(seq_ / "processed/studio/prompts.json", cliSeq / "processed/studio/prompts.json", fs::copy_options::overwrite_existing);
  auto r = test::runCli({"run", test::qs(cliSeq), "--stages", "all"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err.right(2000)));
  r = test::runCli({"run", test::qs(cliSeq), "--stages", kRerunStages.join(','), "--frames", QStringLiteral("%1:%2").arg(kBadBegin).arg(kBadEnd), "--param",
                    QStringLiteral("hand-triangulate.smoothing=%1").arg(kStrongSmoothing), "--param", QStringLiteral("hand-triangulate.noise_m=%1").arg(kNoise)});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err.right(2000)));
  QCOMPARE(bytesOf(cliSeq / "processed/hand_pose_solver/joints_3d.npy"), posesAfterRerun_);
  QCOMPARE(bytesOf(cliSeq / "processed/object_pose_solver/poses_o.npy"), bytesOf(objectPoses()));
  const auto gui = test::runCli({"eval", test::qs(seq_), "--json"});
  const auto cli = test::runCli({"eval", test::qs(cliSeq), "--json"});
  QVERIFY2(gui.exitCode == 0 && cli.exitCode == 0, qPrintable(gui.err + cli.err));
  // The figures, not where the files were read from (the two copies' paths differ).
  std::function<void(nlohmann::json&)> dropFiles = [&](nlohmann::json& j) {
    if (!j.is_object()) return;
    j.erase("files");
    for (auto& [k, v] : j.items()) dropFiles(v);
  };
  auto g = nlohmann::json::parse(gui.out.toStdString()), c = nlohmann::json::parse(cli.out.toStdString());
  dropFiles(g);
  dropFiles(c);
  QVERIFY(g.contains("stages") && g["stages"].contains("joint"));
  for (const char* key : {"stages", "objects", "hands"})
    QVERIFY2(g.value(key, nlohmann::json()) == c.value(key, nlohmann::json()),
             qPrintable(QStringLiteral("%1: GUI %2\nCLI %3").arg(key, QString::fromStdString(g.value(key, nlohmann::json()).dump()),
                                                                 QString::fromStdString(c.value(key, nlohmann::json()).dump()))));
  fs::remove_all(cliRoot);
}

void TestAnnotationStory::manualHandFixIsHeld() {
  auto& w = *w_;
  auto* a = w.annotation();
  const auto load = io::loadSequence(seq_);
  const auto& seq = *load.sequence;
  // The worst right-hand joint in the bad stretch, by the hand-fit result.
  int frame = -1, joint = -1;
  double worst = 0;
  for (int f = kBadBegin; f < kBadEnd; ++f) {
    const auto e = jointErrors(seq_, handJoints(), 0, f, N_);
    for (int j = 0; j < 21; ++j)
      if (e[static_cast<std::size_t>(j)] > worst) worst = e[static_cast<std::size_t>(j)], frame = f, joint = j;
  }
  QVERIFY2(frame >= 0 && worst > 5, qPrintable(QStringLiteral("worst joint error %1 mm").arg(worst)));
  w.requestFrame(frame);
  QVERIFY(QTest::qWaitFor([&] { return w.currentFrame() == frame; }, 30000));
  QTest::keyClick(&w, Qt::Key_J);
  QCOMPARE(a->mode(), AnnotationController::Mode::Joints);
  a->setHand(0);
  // The view where the joint is shown farthest from where it truly is: there a drag fixes most.
  const auto gt = io::readNpy(seq_ / "ground_truth/hand_joints_3d.npy").values<float>();
  const std::size_t gi = ((static_cast<std::size_t>(0) * N_ + frame) * 21 + joint) * 3;
  const Eigen::Vector3d truth(gt[gi], gt[gi + 1], gt[gi + 2]);
  int view = -1;
  double far = 0;
  QPointF from, to;
  for (int v = 0; v < static_cast<int>(seq.realsense.size()); ++v) {
      const auto& cam = seq.realsense[static_cast<std::size_t>(v)];
    const auto pin = pipeline::pinhole(cam);
    const auto shown = a->handJointsAt(0, frame)[static_cast<std::size_t>(joint)];
    if (!shown) continue;
    const auto p = pin.projectWorld(*shown), q = pin.projectWorld(truth);
    if (!p || !q || q->x() < 0 || q->y() < 0 || q->x() >= cam.width || q->y() >= cam.height) continue;
    const double d = (p->head<2>() - q->head<2>()).norm();
    if (d > far) far = d, view = v, from = QPointF(p->x() / cam.width, p->y() / cam.height), to = QPointF(q->x() / cam.width, q->y() / cam.height);
  }
  QVERIFY(view >= 0);
  auto* tile = w.grid()->tile(view);
  QTest::mousePress(tile, Qt::LeftButton, Qt::NoModifier, tile->toWidget(from).toPoint());
  QTest::mouseMove(tile, tile->toWidget((from + to) / 2).toPoint());
  QTest::mouseMove(tile, tile->toWidget(to).toPoint());
  QTest::mouseRelease(tile, Qt::LeftButton, Qt::NoModifier, tile->toWidget(to).toPoint());
  const auto& held = a->session()->constraints().hands;
  QVERIFY(held.count("right"));
  QCOMPARE(held.at("right").back().joint, joint);
  QCOMPARE(held.at("right").back().frame, frame);
  screenshot(w, "06_joint_dragged");
  const std::string before = bytesOf(handJoints());
  beforeFix_ = before;
  w.reoptimiseAround(frame);
  QVERIFY(waitForRun(w, 600000));
  const double after = jointErrors(seq_, handJoints(), 0, frame, N_)[static_cast<std::size_t>(joint)];
  QVERIFY2(after < 0.6 * worst, qPrintable(QStringLiteral("held joint %1 at frame %2: %3 mm -> %4 mm").arg(joint).arg(frame).arg(worst).arg(after)));
  afterFix_ = bytesOf(handJoints());
  screenshot(w, "07_hand_refit");
  qInfo("held joint %d at frame %d: error %.1f mm -> %.1f mm", joint, frame, worst, after);
}

void TestAnnotationStory::undoAndRedo() {
  auto& w = *w_;
  QSignalSpy reloaded(&w, &MainWindow::sequenceReloaded);
  QTest::keyClick(&w, Qt::Key_Z, Qt::ControlModifier);  // the re-fit around the fixed frame
  QVERIFY(reloaded.count() || reloaded.wait(60000));
  QCOMPARE(bytesOf(handJoints()), beforeFix_);
  QTest::keyClick(&w, Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
  QVERIFY(reloaded.count() > 1 || reloaded.wait(60000));
  QCOMPARE(bytesOf(handJoints()), afterFix_);
  screenshot(w, "08_after_undo_redo");
}

void TestAnnotationStory::brushAndEraseAMask() {
  try {
    paintAndErase();
  } catch (const std::exception& e) {
    QFAIL(e.what());
  }
}

void TestAnnotationStory::paintAndErase() {
  auto& w = *w_;
  auto* a = w.annotation();
  QVERIFY(QTest::qWaitFor([&] { return w.currentFrame() >= 0; }, 30000));  // the redo's re-read shows a frame again
  const auto load = io::loadSequence(seq_);
  const auto& cam = load.sequence->realsense[0];
  const fs::path mask = seq_ / "processed/segmentation/studio" / cam.serial / "mask" / ("mask_" + io::frameId(w.currentFrame()) + ".png");
  const std::string before = bytesOf(mask);
  a->setObject(0);
  QTest::keyClick(&w, Qt::Key_B);
  QCOMPARE(a->mode(), AnnotationController::Mode::Brush);
  auto* tile = w.grid()->tile(0);
  // A stroke across the empty top-left corner of the image: object 1 painted there.
  QTest::mousePress(tile, Qt::LeftButton, Qt::NoModifier, tile->toWidget({0.05, 0.05}).toPoint());
  for (double x = 0.06; x <= 0.2; x += 0.02) QTest::mouseMove(tile, tile->toWidget({x, 0.05}).toPoint());
  QTest::mouseRelease(tile, Qt::LeftButton, Qt::NoModifier, tile->toWidget({0.2, 0.05}).toPoint());
  const cv::Mat painted = io::readMaskImage(mask);
  const cv::Rect corner(0, 0, cam.width / 4, cam.height / 8);
  QVERIFY2(cv::countNonZero(painted(corner) == 1) > 500, "the stroke is not in the mask");
  screenshot(w, "09_mask_painted");
  // The eraser takes it away again; undo brings the painted mask back, and the first undo the original.
  QTest::keyClick(&w, Qt::Key_E);
  QTest::mousePress(tile, Qt::LeftButton, Qt::NoModifier, tile->toWidget({0.05, 0.05}).toPoint());
  for (double x = 0.06; x <= 0.2; x += 0.01) QTest::mouseMove(tile, tile->toWidget({x, 0.05}).toPoint());
  QTest::mouseRelease(tile, Qt::LeftButton, Qt::NoModifier, tile->toWidget({0.2, 0.05}).toPoint());
  QVERIFY(cv::countNonZero(io::readMaskImage(mask)(corner) == 1) < cv::countNonZero(painted(corner) == 1) / 4);
  QTest::keyClick(&w, Qt::Key_Z, Qt::ControlModifier);
  QCOMPARE(cv::countNonZero(io::readMaskImage(mask) != painted), 0);
  QTest::keyClick(&w, Qt::Key_Z, Qt::ControlModifier);
  QCOMPARE(bytesOf(mask), before);
  QTest::keyClick(&w, Qt::Key_V);
}

void TestAnnotationStory::killInTheMiddleOfARunLosesNothing() {
  const auto studioState = [&] {
    std::map<std::string, std::string> files;
    for (const char* rel : {"processed/studio/prompts.json", "processed/studio/constraints.json", "processed/studio/history/history.json"})
      files[rel] = bytesOf(seq_ / rel);
    for (const auto& e : fs::directory_iterator(seq_ / "processed/object_pose_solver"))
      if (e.is_regular_file()) files[e.path().filename().string()] = bytesOf(e.path());
    return files;
  };
  const std::string undoText = w_->annotation()->session()->undoText();
  w_.reset();  // the window closes (autosaves); the next one opens the same folder
  const auto before = studioState();
  QTemporaryDir tmp;
  QProcess p;
  auto env = QProcessEnvironment::systemEnvironment();
  env.insert("XDG_CONFIG_HOME", tmp.filePath("config"));
  p.setProcessEnvironment(env);
  p.start(QStringLiteral(HOCAP_STUDIO), {test::qs(seq_), "--run", "object-track", "--autosave-seconds", "0.5"});
  QVERIFY(p.waitForStarted());
  QString err;
  QVERIFY(QTest::qWaitFor([&] {
    p.waitForReadyRead(200);
    err += QString::fromUtf8(p.readAllStandardError());
    return err.contains(QRegularExpression("object-track [1-9][0-9]*/"));
  }, 120000));
  ::kill(static_cast<pid_t>(p.processId()), SIGKILL);
  QVERIFY(p.waitForFinished(10000));
  QVERIFY2(!err.contains("run finished"), qPrintable(err));
  // Nothing of the earlier results or of the annotator's work was damaged.
  QVERIFY(studioState() == before);
  const auto session = nlohmann::json::parse(test::readText(seq_ / "processed/studio/session.json"));
  QVERIFY(session.is_object());
  MainWindow w(nullptr, false);
  w.show();
  w.openSequence(test::qs(seq_));
  QVERIFY(QTest::qWaitFor([&] { return w.isLoaded() && w.currentFrame() >= 0; }, 60000));
  QCOMPARE(w.annotation()->session()->prompts().pointCount(), 4);
  QCOMPARE(w.annotation()->session()->undoText(), undoText);
  QVERIFY(w.annotation()->session()->problems().empty());
  screenshot(w, "10_reopened_after_kill");
}

void TestAnnotationStory::cleanupTestCase() { w_.reset(); }

QTEST_MAIN(TestAnnotationStory)
#include "test_annotation_story.moc"
