// The labelling story under Xvfb, driven as an annotator would: mouse clicks on the image where
// the truth puts each offered target (plus 1 px of noise), Space for an offered target that is
// not visible, Enter for the next image. It must cost no more than one action per visible
// target plus one per image, store what was clicked, keep the annotation hidden until C, let a
// placed label be dragged, go back with PgUp, and resume where the annotator stopped.
#include <QtTest>
#include <random>

#include "annotation_controller.h"
#include "camera_grid.h"
#include "scene_view.h"
#include <QAction>
#include <QMessageBox>
#include <QPushButton>
#include "camera_tile.h"
#include "eval/sequence_evaluation.h"
#include "main_window.h"
#include "quality_report_view.h"
#include <QTableWidget>
#include <QTreeWidget>
#include <fstream>
#include "eval/annotation_sets.h"
#include "eval/label_store.h"
#include "eval/labelling_session.h"
#include "eval/labelling_targets.h"
#include "eval/object_keypoints.h"
#include "eval/reference_2d.h"
#include "io/mesh_io.h"
#include "io/sequence.h"
#include "labelling_view.h"
#include "labelling_window.h"
#include "objects/object_registry.h"
#include "test_support.h"

using namespace hocap;
namespace fs = std::filesystem;

class TestLabellingWindow : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void labellingStory();
  void resumesWhereTheAnnotatorStopped();
  void unknownSetIsRefused();
  void reportAgainstTheLabels();
  void keypointsPickedInTheSceneAreSaved();

 private:
  QTemporaryDir tmp_;
  fs::path registry_;
  io::Sequence seq_;
  std::map<std::pair<std::string, int>, std::map<std::string, Eigen::Vector2d>> truth_;  // (serial, frame) -> target -> uv
  static constexpr int kImages = 6;
};

namespace {

fs::path annotated() { return test::sequenceIn(fs::path(HOCAP_TEST_DATA) / "annotated_a"); }

bool waitShown(views::LabellingView* v, int index) {
  return QTest::qWaitFor([&] { return !v->loading() && v->shownIndex() == index && v->prepared(); }, 30000);
}

QPoint widgetPoint(views::LabellingView* v, const Eigen::Vector2d& px) {
  const QImage& img = v->canvas()->image();
  return v->canvas()->toWidget(QPointF(px.x() / img.width(), px.y() / img.height())).toPoint();
}

// A press, a move and a release, as a mouse sends them.
void drag(QWidget* w, QPoint from, QPoint to) {
  QTest::mousePress(w, Qt::LeftButton, {}, from);
  for (int k = 1; k <= 4; ++k) {
    const QPointF p = QPointF(from) + (QPointF(to) - QPointF(from)) * (k / 4.0);
    QMouseEvent move(QEvent::MouseMove, p, w->mapToGlobal(p), Qt::NoButton, Qt::LeftButton, {});
    QCoreApplication::sendEvent(w, &move);
  }
  QTest::mouseRelease(w, Qt::LeftButton, {}, to);
}

}  // namespace

void TestLabellingWindow::initTestCase() {
  QVERIFY(tmp_.isValid());
  registry_ = fs::path(tmp_.path().toStdString()) / "objects.sqlite";
  // The review window's Validation menu uses the user's registry: here, this one.
  qputenv("HOCAP_REGISTRY", QByteArray::fromStdString(registry_.string()));
  seq_ = *io::loadSequence(annotated()).sequence;
  objects::ObjectRegistry reg(registry_);
  eval::LabelStore store(reg);
  store.createSet("story", 5, eval::sampleLabelImages({&seq_}, kImages, 5));
  std::vector<std::vector<Eigen::Vector3d>> keypoints;
  for (const auto& obj : seq_.objects) keypoints.push_back(eval::objectKeypoints(obj.cleaned_mesh, io::loadMesh(obj.cleaned_mesh)));
  const auto truth = eval::referenceFromGroundTruth(seq_, eval::readGroundTruthSet(seq_), keypoints);
  for (const auto& img : truth.images) {
    auto& m = truth_[{seq_.realsense[static_cast<std::size_t>(img.view)].serial, img.frame}];
    for (std::size_t k = 0; k < img.objects.size(); ++k)
      for (std::size_t i = 0; i < img.objects[k].size(); ++i)
        if (img.objects[k][i]) m[eval::objectTarget(seq_.objects[k].id, static_cast<int>(i))] = *img.objects[k][i];
    for (int s = 0; s < 2; ++s)
      for (std::size_t j = 0; j < img.hands[static_cast<std::size_t>(s)].size(); ++j)
        if (const auto& p = img.hands[static_cast<std::size_t>(s)][j]) m[eval::handTarget(s, static_cast<int>(j))] = *p;
  }
}

void TestLabellingWindow::labellingStory() {
  studio::LabellingWindow window(registry_, "story", "sim");
  window.resize(1600, 950);
  window.show();
  QVERIFY(QTest::qWaitForWindowExposed(&window));
  window.activateWindow();
  QVERIFY(QTest::qWaitForWindowActive(&window));
  auto* view = window.view();
  view->setFocus();
  auto& session = window.session();
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0, 1.0);
  double sumError = 0;
  int clicks = 0;

  // Labels the first four images; the story leaves the last two for the resume test.
  for (int n = 0; n < kImages - 2; ++n) {
    QVERIFY2(waitShown(view, n), "the image loads");
    const auto& img = session.images()[static_cast<std::size_t>(n)];
    const auto& truth = truth_[{img.serial, img.frame}];
    const auto* prep = view->prepared();
    QVERIFY(prep->error.empty());
    // No bias: nothing of the annotation is drawn while labelling.
    for (const auto& m : view->canvas()->markers()) QVERIFY(m.kind != views::TileMarker::Carried);

    std::map<std::string, std::size_t> indexOf;
    for (std::size_t i = 0; i < prep->targets.size(); ++i) indexOf[prep->targets[i].id] = i;
    // A visible target the annotation did not offer: the annotator offers every target (A).
    bool missing = false;
    for (const auto& [id, uv] : truth) missing |= !session.offered(indexOf.at(id));
    if (missing) QTest::keyClick(view, Qt::Key_A);
    std::size_t placed = 0;
    while (const auto cur = session.current()) {
      if (placed == truth.size()) break;  // the rest is not visible: Enter stores them so
      const auto it = truth.find(prep->targets[*cur].id);
      if (it == truth.end()) {
        QTest::keyClick(view, Qt::Key_Space);
        continue;
      }
      const Eigen::Vector2d click = it->second + Eigen::Vector2d(noise(rng), noise(rng));
      QTest::mouseClick(view->canvas(), Qt::LeftButton, {}, widgetPoint(view, click));
      QCOMPARE(session.state(*cur), eval::TargetState::Placed);
      sumError += (*session.point(*cur) - it->second).norm();
      ++clicks, ++placed;
      if (n == 2 && placed == 30) {  // the view mid-image, for the issue
        const fs::path shots = fs::path(HOCAP_TEST_DATA) / "screens";
        fs::create_directories(shots);
        QVERIFY(window.grab().save(QString::fromStdString((shots / "labelling.png").string())));
      }
    }
    QCOMPARE(placed, truth.size());
    if (missing) QTest::keyClick(view, Qt::Key_A);

    if (n == 0 && !truth.empty()) {
      // Drag a placed label 6 px to the right: it moves, nothing else is placed.
      const std::size_t i = indexOf.at(truth.begin()->first);
      const Eigen::Vector2d before = *session.point(i);
      const QPoint from = widgetPoint(view, before), to = widgetPoint(view, before + Eigen::Vector2d(6, 0));
      drag(view->canvas(), from, to);
      QVERIFY2(std::abs((*session.point(i) - before).x() - 6) < 1.0, "the drag moved the label");
      QCOMPARE(session.placedCount(), truth.size());
      drag(view->canvas(), to, from);  // and back, a second action
    }
    // With the Enter below, and the two A presses where every target had to be offered.
    const int actions = session.actions() + 1 + (missing ? 2 : 0);
    const int allowed = static_cast<int>(truth.size()) + 1 + (n == 0 && !truth.empty() ? 2 : 0);  // the drag there and back
    qInfo("image %d: %zu visible targets, %d actions", n, truth.size(), actions);
    QVERIFY2(actions <= allowed, qPrintable(QStringLiteral("image %1: %2 actions for %3 visible targets").arg(n).arg(actions).arg(truth.size())));

    // Compare afterwards: the annotation's points appear, and go again.
    QTest::keyClick(view, Qt::Key_C);
    int carried = 0;
    for (const auto& m : view->canvas()->markers()) carried += m.kind == views::TileMarker::Carried;
    QVERIFY(carried > 0 || truth.empty());
    if (n == 1) {
      const fs::path shots = fs::path(HOCAP_TEST_DATA) / "screens";
      fs::create_directories(shots);
      QVERIFY(window.grab().save(QString::fromStdString((shots / "labelling_compare.png").string())));
    }
    QTest::keyClick(view, Qt::Key_C);
    QTest::keyClick(view, Qt::Key_Return);
  }
  QVERIFY(clicks > 20);
  qInfo("%d clicks, mean distance from the truth %.2f px", clicks, sumError / clicks);
  QVERIFY2(sumError / clicks < 2.0, "clicks land where they were aimed (1 px noise: about 1.25 px)");
  QCOMPARE(session.finishedImages(), kImages - 2);

  // PgUp: the previous image with its labels.
  QVERIFY(waitShown(view, kImages - 2));
  QTest::keyClick(view, Qt::Key_PageUp);
  QVERIFY(waitShown(view, kImages - 3));
  QVERIFY(session.finished());
  const auto& img = session.images()[static_cast<std::size_t>(kImages - 3)];
  const std::size_t visible = truth_[{img.serial, img.frame}].size();
  QCOMPARE(session.placedCount(), visible);
  int labelsDrawn = 0;
  for (const auto& m : view->canvas()->markers()) labelsDrawn += m.kind == views::TileMarker::Label;
  QCOMPARE(static_cast<std::size_t>(labelsDrawn), session.placedCount());
}

void TestLabellingWindow::resumesWhereTheAnnotatorStopped() {
  studio::LabellingWindow window(registry_, "story", "sim");
  window.show();
  QVERIFY(waitShown(window.view(), kImages - 2));  // the first unfinished image
  // What the story stored exports as the --labels JSON, its points near the truth.
  objects::ObjectRegistry reg(registry_);
  eval::LabelStore store(reg);
  std::vector<std::vector<Eigen::Vector3d>> keypoints;
  for (const auto& obj : seq_.objects) keypoints.push_back(eval::objectKeypoints(obj.cleaned_mesh, io::loadMesh(obj.cleaned_mesh)));
  const auto json = store.exportJson("story", seq_, "sim", keypoints);
  int points = 0;
  for (const auto& e : json["images"]) {
    const auto& truth = truth_[{e["serial"].get<std::string>(), e["frame"].get<int>()}];
    for (int s = 0; s < 2; ++s)
      for (int j = 0; j < 21; ++j) {
        const auto& p = e[s == 0 ? "right" : "left"][static_cast<std::size_t>(j)];
        const auto it = truth.find(eval::handTarget(s, j));
        if (p.is_null()) continue;
        QVERIFY(it != truth.end());
        QVERIFY((Eigen::Vector2d(p[0].get<double>(), p[1].get<double>()) - it->second).norm() < 8.0);
        ++points;
      }
  }
  QVERIFY(points > 0);
  QCOMPARE(store.finishedImages("story", "sim").size(), std::size_t{kImages - 2});
  for (const auto& [i, seconds] : store.finishedImages("story", "sim")) QVERIFY(seconds > 0);
}

void TestLabellingWindow::unknownSetIsRefused() {
  try {
    studio::LabellingWindow window(registry_, "no such set", "sim");
    QFAIL("an unknown set opened");
  } catch (const objects::RegistryError& e) {
    QVERIFY(QString(e.what()).contains("no such set"));
  }
  // hocap-studio --label with an unknown set: exit 2, the reason on stderr.
  QProcess p;
  auto env = QProcessEnvironment::systemEnvironment();
  env.insert("HOCAP_REGISTRY", QString::fromStdString(registry_.string()));
  p.setProcessEnvironment(env);
  p.start(HOCAP_STUDIO, {"--label", "no such set"});
  QVERIFY(p.waitForFinished(60000));
  QCOMPARE(p.exitCode(), 2);
  QVERIFY(p.readAllStandardError().contains("no such set"));
}

// The quality report against the story's labels, in the review window's dock: the table is the
// one `hocap eval --labels` computes from the exported set, and a worst image opens its frame.
void TestLabellingWindow::reportAgainstTheLabels() {
  objects::ObjectRegistry reg(registry_);
  eval::LabelStore store(reg);
  const fs::path labels = fs::path(tmp_.path().toStdString()) / "story.json";
  std::ofstream(labels) << store.exportJson("story", seq_, "sim", eval::sequenceKeypoints(seq_, registry_)).dump();
  eval::EvalOptions o;
  o.root = seq_.folder;
  o.labels = labels;
  o.registry = registry_;
  const auto expected = eval::evaluateSequence(seq_, o);

  studio::MainWindow window(nullptr, false);
  window.resize(1800, 1000);
  window.show();
  QSignalSpy opened(&window, &studio::MainWindow::sequenceOpened);
  window.openSequence(QString::fromStdString(seq_.folder.string()));
  QVERIFY(opened.wait(60000));
  QSignalSpy ready(&window, &studio::MainWindow::qualityReportReady);
  window.runQualityReport("story", "sim");
  QVERIFY(ready.wait(120000));
  QVERIFY(ready.front().front().toBool());
  auto* report = window.qualityReport();
  QVERIFY(report->isVisible());
  const auto& joint = expected.stages[2];
  QVERIFY(joint.present);
  const auto stats = eval::statsOf(joint.errors.tracks.at("object").values);
  QCOMPARE(report->table()->item(2, 0)->text(), QStringLiteral("%1 (%2)").arg(stats.mean, 0, 'f', 2).arg(stats.std, 0, 'f', 2));
  QCOMPARE(report->histogram()->values()[0].size(), joint.errors.tracks.at("object").values.size());
  QVERIFY(report->worst()->topLevelItemCount() > 0);
  // Worst first.
  for (int i = 1; i < report->worst()->topLevelItemCount(); ++i)
    QVERIFY(report->worst()->topLevelItem(i - 1)->text(0).toDouble() >= report->worst()->topLevelItem(i)->text(0).toDouble());
  const fs::path shots = fs::path(HOCAP_TEST_DATA) / "screens";
  fs::create_directories(shots);
  QVERIFY(window.grab().save(QString::fromStdString((shots / "quality_report.png").string())));

  auto* worst = report->worst()->topLevelItem(0);
  const int view = worst->data(0, Qt::UserRole).toInt(), frame = worst->data(0, Qt::UserRole + 1).toInt();
  qInfo("worst image: view %d frame %d (%s px)", view, frame, qPrintable(worst->text(0)));
  emit report->worst()->itemDoubleClicked(worst, 0);
  const bool reached = QTest::qWaitFor([&] { return window.currentFrame() == frame; }, 20000);
  qInfo("now frame %d, enlarged %d", window.currentFrame(), window.grid()->enlarged());
  QVERIFY(reached);
  QCOMPARE(window.grid()->enlarged(), view);
}

// Validation > Pick object keypoints: picks on the object in the 3D view (the click itself is
// test_scene_view's) become vertex ids of its cleaned mesh in the registry, 4 to 8 of them.
void TestLabellingWindow::keypointsPickedInTheSceneAreSaved() {
  const auto& obj = seq_.objects[0];
  {
    objects::ObjectRegistry reg(registry_);
    if (!reg.contains(obj.id)) {
      objects::ObjectRecord r;
      r.id = obj.id;
      r.cleaned_mesh = obj.cleaned_mesh;
      r.textured_mesh = obj.cleaned_mesh;
      reg.add(r);
    }
  }
  const auto mesh = io::loadMesh(obj.cleaned_mesh);
  studio::MainWindow window(nullptr, false);
  window.show();
  QSignalSpy opened(&window, &studio::MainWindow::sequenceOpened);
  window.openSequence(QString::fromStdString(seq_.folder.string()));
  QVERIFY(opened.wait(60000));
  window.annotation()->setObject(0);
  window.pickKeypointsAction()->trigger();
  QVERIFY(window.scene()->picking());
  const std::vector<int> want{3, 17, 42, 99};
  // A pick near each vertex (0.1 mm off) stores that vertex; a pick on another object does nothing.
  for (int v : want) emit window.scene()->objectPicked(0, mesh.vertices[static_cast<std::size_t>(v)].cast<double>() + Eigen::Vector3d(0.0001, 0, 0));
  if (seq_.objects.size() > 1) emit window.scene()->objectPicked(1, Eigen::Vector3d::Zero());
  QSignalSpy saved(&window, &studio::MainWindow::keypointsSaved);
  // The story labelled this object's keypoints: saving new ones asks first; the test says yes.
  bool asked = false;
  QTimer::singleShot(300, &window, [&asked] {
    if (auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget())) {
      asked = box->text().contains("stored by number");
      box->button(QMessageBox::Yes)->click();
    }
  });
  window.pickKeypointsAction()->trigger();
  QVERIFY(asked);
  QCOMPARE(saved.count(), 1);
  QVERIFY(!window.scene()->picking());
  objects::ObjectRegistry reg(registry_);
  QCOMPARE(reg.find(obj.id)->keypoint_vertices, want);
  // And the labels are placed on them from now on.
  const auto keypoints = eval::sequenceKeypoints(seq_, registry_);
  QCOMPARE(keypoints[0].front(), mesh.vertices[3].cast<double>());
}

QTEST_MAIN(TestLabellingWindow)
#include "test_labelling_window.moc"
