// The annotated scene: poses read from the stage folders (joint first, else object and hand
// results) and drawn with the core rasteriser. Drawn at the synthetic ground truth, it must
// reproduce the ground-truth label masks: the conventions (xyzw, object to world, hand rows,
// label values) of every later stage hang on this.
#include <QtTest>

#include "io/image_io.h"
#include "io/sequence.h"
#include "pipeline/annotation_scene.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace hocap;

class TestAnnotationScene : public QObject {
  Q_OBJECT
 private slots:
  void groundTruthPosesRedrawTheGroundTruthMasks();
  void jointResultsComeFirst();
};

namespace {
struct Tree {
  test::TempDir dir{"annotation-scene"};
  fs::path root, seq;
  Tree() {
    root = test::copyTree(fs::path(HOCAP_TEST_DATA) / "synth_a", dir.path() / "root");
    seq = test::sequenceIn(root);
  }
  void place(const char* gtFile, const char* folder) {
    fs::create_directories(seq / "processed" / folder);
    fs::copy_file(seq / "ground_truth" / gtFile, seq / "processed" / folder / gtFile, fs::copy_options::overwrite_existing);
  }
};
}  // namespace

void TestAnnotationScene::groundTruthPosesRedrawTheGroundTruthMasks() {
  Tree t;
  t.place("poses_o.npy", "object_pose_solver");
  t.place("poses_m.npy", "hand_pose_solver");
  const auto load = io::loadSequence(t.seq);
  QVERIFY(load.sequence);
  pipeline::StageContext ctx;
  ctx.sequence = &*load.sequence;
  ctx.root = t.seq;
  const auto poses = pipeline::readAnnotationPoses(ctx);
  QCOMPARE(poses.sources.size(), std::size_t{2});
  const pipeline::SceneMeshes scene(*load.sequence, {});
  double agree = 0, total = 0;
  for (int f : {0, 15, 29})
    for (const auto& cam : load.sequence->realsense) {
      geometry::Rasterizer r(geometry::PinholeCamera{cam.K, *cam.world_from_cam, cam.width, cam.height});
      r.clear();
      scene.draw(r, poses, f);
      const cv::Mat truth = io::readMaskImage(t.seq / "ground_truth/masks" / cam.serial / ("mask_" + io::frameId(f) + ".png"));
      const cv::Mat fg = (truth > 0) | (r.labels() > 0);
      agree += cv::countNonZero(fg & (truth == r.labels()));
      total += cv::countNonZero(fg);
    }
  qInfo("label agreement with the ground-truth masks: %.4f of %.0f foreground pixels", agree / total, total);
  QVERIFY(total > 10000);
  QVERIFY(agree / total > 0.98);
}

void TestAnnotationScene::jointResultsComeFirst() {
  Tree t;
  t.place("poses_o.npy", "object_pose_solver");
  t.place("poses_o.npy", "joint_pose_solver");
  const auto load = io::loadSequence(t.seq);
  pipeline::StageContext ctx;
  ctx.sequence = &*load.sequence;
  ctx.root = t.seq;
  auto poses = pipeline::readAnnotationPoses(ctx);
  QCOMPARE(poses.sources.size(), std::size_t{1});
  QVERIFY(poses.sources[0].string().find("joint_pose_solver") != std::string::npos);
  QVERIFY(poses.objects[0][0]);
  QVERIFY(!poses.hands[0][0]);  // no hand results: every frame absent
  poses = pipeline::readAnnotationPoses(ctx, pipeline::PoseSource::Separate);
  QVERIFY(poses.sources[0].string().find("object_pose_solver") != std::string::npos);
}

QTEST_GUILESS_MAIN(TestAnnotationScene)
#include "test_annotation_scene.moc"
