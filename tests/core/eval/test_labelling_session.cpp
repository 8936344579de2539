// One annotator's labelling session (core, no GUI): which target a click places, "not
// visible", finishing an image stores every unplaced target as not visible, a second visit
// loads what was stored, and the image source offers exactly what the annotation shows.
#include <QtTest>

#include "eval/annotation_sets.h"
#include "eval/label_store.h"
#include "eval/labelling_session.h"
#include "eval/labelling_targets.h"
#include "eval/object_keypoints.h"
#include "eval/reference_2d.h"
#include "io/mesh_io.h"
#include "io/sequence.h"
#include "objects/object_registry.h"
#include "test_support.h"

using namespace hocap;
namespace fs = std::filesystem;

class TestLabellingSession : public QObject {
  Q_OBJECT
 private slots:
  void clicksPlaceTargetsInOrder();
  void sourceOffersWhatTheAnnotationShows();
  void thumbnailRingsTheKeypoint();
};

namespace {
fs::path annotated() { return test::sequenceIn(fs::path(HOCAP_TEST_DATA) / "annotated_a"); }
}  // namespace

void TestLabellingSession::clicksPlaceTargetsInOrder() {
  QTemporaryDir tmp;
  objects::ObjectRegistry reg(fs::path(tmp.path().toStdString()) / "r.sqlite");
  eval::LabelStore store(reg);
  store.createSet("s", 1, {{0, "/x/seq", "cam", 3}, {1, "/x/seq", "cam", 7}});
  QVERIFY_THROWS_EXCEPTION(objects::RegistryError, eval::LabellingSession(store, "nope", "a"));
  QVERIFY_THROWS_EXCEPTION(std::invalid_argument, eval::LabellingSession(store, "s", ""));
  eval::LabellingSession session(store, "s", "a");
  QCOMPARE(session.firstUnfinished().value(), 0);

  const std::vector<std::string> targets{"obj/0", "obj/1", "right/0", "right/1"};
  session.begin(0, targets, {true, false, true, true});  // obj/1 not expected here
  QCOMPARE(session.current().value(), std::size_t{0});
  session.place({10, 20}, 1.0);
  QCOMPARE(session.current().value(), std::size_t{2});  // skips the one not offered
  session.notVisible(2.0);
  QCOMPARE(session.state(2), eval::TargetState::NotVisible);
  QCOMPARE(session.current().value(), std::size_t{3});
  session.place({30, 40}, 3.0);
  QVERIFY(!session.current());  // all offered ones done
  session.move(0, {11, 21}, 3.5);
  session.finish(4.0);
  QCOMPARE(session.actions(), 5);  // place, not visible, place, move, next
  QVERIFY(session.finished());
  QCOMPARE(session.firstUnfinished().value(), 1);
  QCOMPARE(session.finishedImages(), 1);
  QCOMPARE(session.meanSecondsPerImage(), 4.0);

  // Stored: the two points and the "not visible"; the target not offered has no label at all
  // (an annotation's miss is not a "not visible").
  std::map<std::string, std::optional<Eigen::Vector2d>> stored;
  for (const auto& l : store.labels("s", 0, "a")) stored[l.target] = l.uv;
  QCOMPARE(stored.size(), std::size_t{3});
  QCOMPARE(*stored["obj/0"], Eigen::Vector2d(11, 21));
  QCOMPARE(*stored["right/1"], Eigen::Vector2d(30, 40));
  QVERIFY(!stored["right/0"]);
  QVERIFY(!stored.count("obj/1"));
  const auto info = store.sets().front();
  QCOMPARE(info.labelled_images, 1);
  QCOMPARE(info.annotators, std::vector<std::string>{"a"});

  // A second visit shows what was stored and adds to the time.
  session.begin(0, targets, {true, false, true, true});
  QCOMPARE(session.placedCount(), std::size_t{2});
  QCOMPARE(session.secondsBefore(), 4.0);
  QVERIFY(!session.current());
  session.clear(3);  // reopened, and current; the image is not finished any more
  QCOMPARE(session.current().value(), std::size_t{3});
  QCOMPARE(session.state(3), eval::TargetState::Open);
  QVERIFY(!session.finished());
  QCOMPARE(session.firstUnfinished().value(), 0);
  session.finish(6.0);

  // An import over finished work keeps the time it took.
  const fs::path file = fs::path(tmp.path().toStdString()) / "in.json";
  test::writeText(file, R"({"images": [{"serial": "cam", "frame": 3, "right": [[1, 2]]}]})");
  io::Sequence fake;
  fake.folder = "/x/seq";
  QCOMPARE(store.importJson("s", fake, "a", file), 1);
  QCOMPARE(store.finishedImages("s", "a").at(0), 6.0);
  // Only a mark: another annotator with nothing but a finished empty image is not listed.
  store.setLabel("s", 1, "b", {eval::kImageFinished, std::nullopt, 1.0});
  QCOMPARE(store.sets().front().annotators, std::vector<std::string>{"a"});
  QVERIFY_THROWS_EXCEPTION(objects::RegistryError, store.createSet("bad", 1, {{3, "/x/seq", "cam", 1}}));  // indices are 0..n-1
  QVERIFY(store.hasLabelsOf("obj"));
  QVERIFY(!store.hasLabelsOf("ob"));

  // Offering every target brings the one not expected in.
  session.begin(1, targets, {false, false, false, false});
  QVERIFY(!session.current());
  session.setShowAll(true);
  QCOMPARE(session.current().value(), std::size_t{0});
  session.select(1);
  session.place({5, 5}, 1.0);
  QCOMPARE(session.state(1), eval::TargetState::Placed);
  QCOMPARE(session.current().value(), std::size_t{2});
}

void TestLabellingSession::sourceOffersWhatTheAnnotationShows() {
  const auto seq = *io::loadSequence(annotated()).sequence;
  QTemporaryDir tmp;
  const fs::path regFile = fs::path(tmp.path().toStdString()) / "r.sqlite";
  eval::LabellingSource source(regFile);
  const auto keypoints = eval::sequenceKeypoints(seq, regFile);
  const auto truth = eval::referenceFromGroundTruth(seq, eval::readGroundTruthSet(seq), keypoints);
  const std::string folder = fs::absolute(seq.folder).lexically_normal().generic_string();
  int offered = 0, agree = 0, compared = 0;
  for (const auto& img : truth.images) {
    if (img.frame % 10 != 3) continue;
    const auto p = source.prepare({0, folder, seq.realsense[static_cast<std::size_t>(img.view)].serial, img.frame});
    QVERIFY2(p.error.empty(), p.error.c_str());
    QCOMPARE(p.annotation, std::string("Jointly refined"));
    QCOMPARE(p.bgr.cols, seq.realsense[static_cast<std::size_t>(img.view)].width);
    QCOMPARE(p.targets.size(), p.predicted.size());
    for (std::size_t i = 0; i < p.targets.size(); ++i) {
      const auto& t = p.targets[i];
      std::optional<Eigen::Vector2d> want;
      if (t.object >= 0 && !img.objects[static_cast<std::size_t>(t.object)].empty()) want = img.objects[static_cast<std::size_t>(t.object)][static_cast<std::size_t>(t.keypoint)];
      if (t.side >= 0 && !img.hands[static_cast<std::size_t>(t.side)].empty()) want = img.hands[static_cast<std::size_t>(t.side)][static_cast<std::size_t>(t.joint)];
      offered += p.predicted[i].has_value();
      agree += p.predicted[i].has_value() == want.has_value();
      ++compared;
      // Where both have it, the jointly refined annotation is within a few px of the truth.
      if (p.predicted[i] && want) QVERIFY((*p.predicted[i] - *want).norm() < 10.0);
    }
  }
  qInfo("%d of %d targets offered; the offer matches the truth's visibility for %d", offered, compared, agree);
  QVERIFY(offered > compared / 3);
  QVERIFY(agree >= compared * 97 / 100);
  // A recording that is not there: an error naming it, no throw.
  const auto missing = source.prepare({0, "/no/such/recording", "cam", 0});
  QVERIFY(missing.bgr.empty());
  QVERIFY(missing.error.find("/no/such/recording") != std::string::npos);
}

void TestLabellingSession::thumbnailRingsTheKeypoint() {
  const auto seq = *io::loadSequence(annotated()).sequence;
  const auto mesh = io::loadMesh(seq.objects[0].cleaned_mesh);
  const auto keypoints = eval::farthestPointSample(mesh.vertices, 8);
  const cv::Mat a = eval::keypointThumbnail(mesh, keypoints[0], 64), b = eval::keypointThumbnail(mesh, keypoints[1], 64);
  QCOMPARE(a.rows, 64);
  QCOMPARE(a.type(), CV_8UC3);
  int ring = 0, lit = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const auto& p = a.at<cv::Vec3b>(y, x);
      ring += p == cv::Vec3b(40, 40, 255);
      lit += p != cv::Vec3b(48, 40, 36) && p != cv::Vec3b(40, 40, 255);  // the shaded mesh
    }
  QVERIFY(ring > 10);
  QVERIFY2(lit > 64 * 64 / 5, "the mesh fills the picture");
  QVERIFY(cv::norm(a, b) > 0);  // another keypoint, another view
  QCOMPARE(eval::nearestVertex(mesh, mesh.vertices[5].cast<double>() + Eigen::Vector3d(1e-5, 0, 0)), 5);
  QCOMPARE(eval::nearestVertex(io::TriangleMesh{}, Eigen::Vector3d::Zero()), -1);
}

QTEST_MAIN(TestLabellingSession)
#include "test_labelling_session.moc"
