// `hocap run --stages labels` on a synthetic recording: label files numpy reads with HO-Cap's
// exact keys, dtypes and shapes; seg_mask against the ground-truth masks (drawn from the
// pipeline's own tracked poses: the acceptance; from the ground-truth poses: the conventions);
// the no-overwrite rule on the root poses and the labels; range runs; missing inputs.
#include <QtTest>

#include <chrono>
#include <nlohmann/json.hpp>

#include "io/annotation_files.h"
#include "io/npy.h"
#include "io/sequence.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace hocap;
using test::qs;

class TestRunLabels : public QObject {
  Q_OBJECT
 private slots:
  void trackedPosesGiveMasksOfTheTruth();
  void groundTruthPosesGiveTheTruth();
  void existingAnnotationsAreKept();
  void rangeRunTouchesOnlyItsFrames();
  void missingPosesStopTheStage();
};

namespace {

struct Tree {
  test::TempDir dir;
  fs::path root, seq;
  explicit Tree(const std::string& name) : dir(name) {
    root = test::copyTree(fs::path(HOCAP_TEST_DATA) / "synth_a", dir.path() / "root");
    seq = test::sequenceIn(root);
  }
  // The ground truth where object-track and hand-fit put their results.
  void placeTruth() const {
    for (const auto& [file, folder] : {std::pair{"poses_o.npy", "object_pose_solver"}, std::pair{"poses_m.npy", "hand_pose_solver"}}) {
      fs::create_directories(seq / "processed" / folder);
      fs::copy_file(seq / "ground_truth" / file, seq / "processed" / folder / file, fs::copy_options::overwrite_existing);
    }
  }
  QStringList serials() const {
    QStringList out;
    const auto load = io::loadSequence(seq);
    for (const auto& c : load.sequence->realsense) out << QString::fromStdString(c.serial);
    return out;
  }
};

// Every label file of the sequence, checked by numpy: keys, dtypes, shapes, mask values.
const char* kCheckLabels = R"(
import numpy as np, sys, os
seq, frames, serials, K = sys.argv[1], [int(x) for x in sys.argv[2].split(',')], sys.argv[3].split(','), int(sys.argv[4])
want = {'cam_K': ('float32', (3, 3)), 'obj_poses': ('float32', (K, 4, 4)), 'hand_joints_3d': ('float32', (2, 21, 3)),
        'hand_joints_2d': ('int64', (2, 21, 2)), 'seg_mask': ('uint8', (480, 640)), 'obj_class_inds': ('int64', (K,)),
        'obj_class_names': ('U', (K,))}
n = 0
for s in serials:
    for f in frames:
        p = os.path.join(seq, s, 'label_%06d.npz' % f)
        d = np.load(p)
        assert sorted(d.files) == sorted(want), (p, d.files)
        for k, (dt, sh) in want.items():
            a = d[k]
            ok = a.dtype.kind == 'U' if dt == 'U' else a.dtype == np.dtype(dt)
            assert ok and a.shape == sh, (p, k, a.dtype, a.shape)
        assert set(np.unique(d['seg_mask'])) <= set([0, 5, 6] + list(range(1, K + 1))), (p, np.unique(d['seg_mask']))
        j2 = d['hand_joints_2d']
        inside = (j2[..., 0] >= 0) & (j2[..., 0] < 640) & (j2[..., 1] >= 0) & (j2[..., 1] < 480)
        assert np.all(inside | np.all(j2 == -1, axis=-1)), p
        n += 1
print(n)
)";

// seg_mask against ground_truth/masks over the frames where the truth shows more than 500 px
// of a label: IoU per object (hand) and view, the sums of intersections over the sums of
// unions of those frames; and per single image, for information. One JSON line.
const char* kIoU = R"(
import numpy as np, sys, os, json
from PIL import Image
seq, serials, N, K = sys.argv[1], sys.argv[2].split(','), int(sys.argv[3]), int(sys.argv[4])
views, images = {}, {'objects': [], 'hands': []}
for s in serials:
    for f in range(N):
        seg = np.load(os.path.join(seq, s, 'label_%06d.npz' % f))['seg_mask']
        gt = np.array(Image.open(os.path.join(seq, 'ground_truth', 'masks', s, 'mask_%06d.png' % f)))
        for l in list(range(1, K + 1)) + [5, 6]:
            t, p = gt == l, seg == l
            if t.sum() <= 500: continue
            i, u = float((t & p).sum()), float((t | p).sum())
            v = views.setdefault((s, l), [0.0, 0.0])
            v[0] += i
            v[1] += u
            images['objects' if l <= K else 'hands'].append(i / u)
out = {}
for kind in ('objects', 'hands'):
    per = [i / u for (s, l), (i, u) in views.items() if (l <= K) == (kind == 'objects')]
    img = images[kind]
    out[kind] = {'min': min(per), 'mean': sum(per) / len(per), 'n': len(per), 'image_min': min(img),
                 'image_mean': sum(img) / len(img), 'images': len(img), 'images_below_0.9': sum(x < 0.9 for x in img)}
print(json.dumps(out))
)";

QString allFrames(int n) {
  QStringList f;
  for (int i = 0; i < n; ++i) f << QString::number(i);
  return f.join(',');
}

nlohmann::json runJson(const fs::path& seq) { return nlohmann::json::parse(test::readText(seq / "processed/labels/run.json")); }

nlohmann::json iou(const Tree& t) {
  const auto r = test::runPython(kIoU, {qs(t.seq), t.serials().join(','), "30", "2"});
  if (r.exitCode != 0) qWarning("%s", qPrintable(r.err));
  return nlohmann::json::parse(r.out.toStdString());
}

void printIoU(const char* what, const nlohmann::json& j) {
  for (const char* kind : {"objects", "hands"}) {
    const auto& k = j[kind];
    qInfo("%s, %s: IoU per view min %.3f mean %.3f (%d views); per image min %.3f mean %.3f, %d of %d below 0.9", what, kind,
          k["min"].get<double>(), k["mean"].get<double>(), k["n"].get<int>(), k["image_min"].get<double>(), k["image_mean"].get<double>(),
          k["images_below_0.9"].get<int>(), k["images"].get<int>());
  }
}

// The stage's own hocap info check: no problem about what it wrote.
void infoAccepts(const fs::path& seq) {
  const auto r = test::runCli({"info", qs(seq), "--json"});
  const auto j = nlohmann::json::parse(r.out.toStdString());
  for (const auto& p : j["problems"]) qWarning("info problem: %s: %s", p["file"].get<std::string>().c_str(), p["message"].get<std::string>().c_str());
  QVERIFY2(r.exitCode == 0 && j["problems"].empty(), qPrintable(r.err));
  QVERIFY(j["annotations"].contains("poses_o.npy"));
}

void shiftObject(const fs::path& file, int object, float dx) {
  auto a = io::readNpy(file);
  auto v = a.values<float>();
  const std::size_t N = a.shape[1];
  for (std::size_t f = 0; f < N; ++f) v[(static_cast<std::size_t>(object) * N + f) * 7 + 4] += dx;
  io::writeNpy(file, io::NpyArray::from<float>(a.shape, v));
}

}  // namespace

void TestRunLabels::trackedPosesGiveMasksOfTheTruth() {
  Tree t("run-labels-tracked");
  const auto r = test::runCli({"run", qs(t.seq), "--stages", "segment,hand-detect,hand-triangulate,object-init,object-track,hand-fit,labels"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
  const auto run = runJson(t.seq);
  qInfo("labels stage: %.2f s on 30 frames x 8 views (%d threads)", run["seconds"].get<double>(), run["threads"].get<int>());
  const auto py = test::runPython(kCheckLabels, {qs(t.seq), allFrames(30), t.serials().join(','), "2"});
  QVERIFY2(py.exitCode == 0, qPrintable(py.err));
  QCOMPARE(py.out.trimmed(), QString("240"));
  const auto j = iou(t);
  printIoU("tracked poses", j);
  // The acceptance: per object and view. Single images of the small synthetic objects (500 to
  // 2000 px) drop below that where object-track is 2 mm off or hand-fit misplaces a finger
  // over them; the ground-truth poses below show the drawing itself is exact.
  QCOMPARE(j["objects"]["n"].get<int>(), 16);
  QVERIFY(j["objects"]["min"].get<double>() > 0.9);
  QVERIFY(j["objects"]["image_mean"].get<double>() > 0.9);
  for (const char* f : {"poses_o.npy", "poses_m.npy", "poses_pv.npy"}) QVERIFY(fs::exists(t.seq / f));
  infoAccepts(t.seq);
}

void TestRunLabels::groundTruthPosesGiveTheTruth() {
  Tree t("run-labels-gt");
  t.placeTruth();
  const auto ws = t.dir.path() / "workspace";
  const auto one = test::runCli({"run", qs(t.seq), "--stages", "labels", "--threads", "1", "--workspace", qs(ws)});
  QVERIFY2(one.exitCode == 0, qPrintable(one.err + one.out));
  const auto r = test::runCli({"run", qs(t.seq), "--stages", "labels", "--threads", "2"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
  const auto j = iou(t);
  printIoU("ground-truth poses", j);
  QVERIFY(j["objects"]["min"].get<double>() > 0.99);
  QVERIFY(j["objects"]["image_min"].get<double>() > 0.95);  // a few edge pixels where a hand crosses
  QVERIFY(j["hands"]["image_min"].get<double>() > 0.9);

  // The same bytes whatever the thread count.
  const auto load = io::loadSequence(t.seq);
  const auto& seq = *load.sequence;
  for (const auto& c : seq.realsense)
    for (int f : {0, 17, 29}) QVERIFY(io::readFileBytes(seq.labelPath(c.serial, f)) == io::readFileBytes(ws / c.serial / ("label_" + io::frameId(f) + ".npz")));
  for (const char* f : {"poses_o.npy", "poses_m.npy", "poses_pv.npy"}) QVERIFY(io::readFileBytes(t.seq / f) == io::readFileBytes(ws / f));

  // Contents: object to camera, joints in the camera frame (row 0 right), their projections.
  const auto gtO = io::readNpy(t.seq / "ground_truth/poses_o.npy").values<float>();
  const auto gtJ = io::readNpy(t.seq / "ground_truth/hand_joints_3d.npy").values<float>();
  double poseErr = 0, jointErr = 0, pxErr = 0;
  int drawn2d = 0;
  for (const auto& c : seq.realsense)
    for (int f : {0, 11, 29}) {
      const auto l = io::readLabelFrame(seq.labelPath(c.serial, f), 480, 640);
      QCOMPARE(l.obj_class_inds, (std::vector<std::int64_t>{66, 67}));  // after the 66 rows of hocap-objects.tsv
      QCOMPARE(l.obj_class_names, (std::vector<std::string>{"S01_1", "S01_2"}));
      QVERIFY((l.cam_K.cast<double>() - c.K).norm() < 1e-3);
      const Eigen::Isometry3d camFromWorld = c.world_from_cam->inverse();
      for (int k = 0; k < 2; ++k) {
        const Eigen::Isometry3d want = camFromWorld * io::poseFromXyzwT(gtO.data() + (static_cast<std::size_t>(k) * 30 + f) * 7);
        poseErr = std::max(poseErr, (l.obj_poses[static_cast<std::size_t>(k)].cast<double>() - want.matrix()).norm());
      }
      for (int s = 0; s < 2; ++s)
        for (int jn = 0; jn < 21; ++jn) {
          const float* g = gtJ.data() + ((static_cast<std::size_t>(s) * 30 + f) * 21 + jn) * 3;
          if (g[0] == -1) continue;
          const Eigen::Vector3d want = camFromWorld * Eigen::Vector3d(g[0], g[1], g[2]);
          const Eigen::Vector3d got = l.hand_joints_3d[static_cast<std::size_t>(s)][static_cast<std::size_t>(jn)].cast<double>();
          jointErr = std::max(jointErr, (got - want).norm());
          const auto& p2 = l.hand_joints_2d[static_cast<std::size_t>(s)][static_cast<std::size_t>(jn)];
          if (p2[0] < 0) continue;
          const Eigen::Vector3d uvw = c.K * got;
          pxErr = std::max(pxErr, (uvw.head<2>() / uvw.z() - p2.cast<double>()).norm());
          ++drawn2d;
        }
    }
  qInfo("obj_poses max error %.2e, joints max %.2e m, 2D max %.2f px over %d joints", poseErr, jointErr, pxErr, drawn2d);
  QVERIFY(poseErr < 1e-4);
  QVERIFY(jointErr < 1e-4);
  QVERIFY(pxErr <= 0.71 && drawn2d > 500);

  // Root poses: the annotated ones; without refined HoloLens poses the raw ones, said so.
  const auto rootO = io::readNpy(t.seq / "poses_o.npy");
  QCOMPARE(rootO.shape, (std::vector<std::size_t>{2, 30, 7}));
  const auto o = rootO.values<float>();
  for (std::size_t i = 0; i < o.size(); i += 7)
    QVERIFY((io::poseFromXyzwT(o.data() + i).matrix() - io::poseFromXyzwT(gtO.data() + i).matrix()).norm() < 1e-5);
  QVERIFY(io::readFileBytes(t.seq / "poses_m.npy") == io::readFileBytes(t.seq / "ground_truth/poses_m.npy"));
  QCOMPARE(io::readNpy(t.seq / "poses_pv.npy").shape, (std::vector<std::size_t>{30, 7}));
  QVERIFY(io::readNpy(t.seq / "poses_pv.npy").values<float>() == io::readNpy(t.seq / "holo_pv_poses_raw.npy").values<float>());
  const auto run = runJson(t.seq);
  QVERIFY(run["parameters"]["poses_pv_source"].get<std::string>().ends_with("holo_pv_poses_raw.npy"));
  QVERIFY(run.dump().find("no refined HoloLens poses") != std::string::npos);
  QVERIFY(fs::exists(t.seq / "processed/labels/quality.json"));
  infoAccepts(t.seq);
}

void TestRunLabels::existingAnnotationsAreKept() {
  Tree t("run-labels-keep");
  t.placeTruth();
  // A released annotation at the root, unlike what the stage would write.
  fs::copy_file(t.seq / "ground_truth/poses_o.npy", t.seq / "poses_o.npy");
  shiftObject(t.seq / "poses_o.npy", 1, 0.05f);
  const auto released = io::readFileBytes(t.seq / "poses_o.npy");
  const auto r = test::runCli({"run", qs(t.seq), "--stages", "labels"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
  QVERIFY(io::readFileBytes(t.seq / "poses_o.npy") == released);
  QVERIFY2(r.err.contains("poses_o.npy exists, kept; --overwrite replaces it"), qPrintable(r.err));
  QVERIFY(fs::exists(t.seq / "poses_m.npy"));  // what was missing is written
  QVERIFY(runJson(t.seq).dump().find("poses_o.npy exists, kept") != std::string::npos);
  QVERIFY(!fs::exists(t.seq / "processed/backup/labels"));

  // The labels now exist too: a second run keeps them, though the poses changed.
  const auto serial = t.serials().first().toStdString();
  const auto label = t.seq / serial / "label_000004.npz";
  const auto labelBytes = io::readFileBytes(label);
  shiftObject(t.seq / "processed/object_pose_solver/poses_o.npy", 0, 0.03f);
  const auto again = test::runCli({"run", qs(t.seq), "--stages", "labels"});
  QVERIFY2(again.exitCode == 0, qPrintable(again.err + again.out));
  QVERIFY(io::readFileBytes(label) == labelBytes);
  QVERIFY2(again.err.contains("30 label files exist (frames 0:30), kept; --overwrite replaces them"), qPrintable(again.err));
  QCOMPARE(runJson(t.seq)["parameters"]["labels_written"].get<int>(), 0);

  // --overwrite replaces both; the old ones are in the backup.
  const auto over = test::runCli({"run", qs(t.seq), "--stages", "labels", "--overwrite", "--json"});
  QVERIFY2(over.exitCode == 0, qPrintable(over.err + over.out));
  QVERIFY(io::readFileBytes(t.seq / "poses_o.npy") != released);
  QVERIFY(io::readFileBytes(label) != labelBytes);
  const fs::path backup = nlohmann::json::parse(over.out.toStdString())["stages"][0]["backup"].get<std::string>();
  QVERIFY(backup.string().find("processed/backup/labels/") != std::string::npos);
  QVERIFY(io::readFileBytes(backup / "poses_o.npy") == released);
  QVERIFY(io::readFileBytes(backup / serial / "label_000004.npz") == labelBytes);
}

void TestRunLabels::rangeRunTouchesOnlyItsFrames() {
  Tree t("run-labels-range");
  t.placeTruth();
  // A first run over a range: only its labels, the other frames of the root poses unset.
  auto r = test::runCli({"run", qs(t.seq), "--stages", "labels", "--frames", "5:8"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
  const auto serial = t.serials().first().toStdString();
  for (int f = 0; f < 30; ++f) QCOMPARE(fs::exists(t.seq / serial / ("label_" + io::frameId(f) + ".npz")), f >= 5 && f < 8);
  auto o = io::readNpy(t.seq / "poses_o.npy").values<float>();
  QVERIFY(o[4 * 7] == -1 && o[5 * 7 + 3] != -1 && o[8 * 7] == -1);

  // Everything, then a range again with moved poses: only the range's frames change.
  r = test::runCli({"run", qs(t.seq), "--stages", "labels", "--overwrite"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
  std::vector<std::vector<std::byte>> before;
  for (int f = 0; f < 30; ++f) before.push_back(io::readFileBytes(t.seq / serial / ("label_" + io::frameId(f) + ".npz")));
  const auto oBefore = io::readNpy(t.seq / "poses_o.npy").values<float>();
  const auto mBefore = io::readFileBytes(t.seq / "poses_m.npy");
  shiftObject(t.seq / "processed/object_pose_solver/poses_o.npy", 0, 0.02f);
  r = test::runCli({"run", qs(t.seq), "--stages", "labels", "--frames", "10:20", "--overwrite"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
  for (int f = 0; f < 30; ++f) {
    const bool same = io::readFileBytes(t.seq / serial / ("label_" + io::frameId(f) + ".npz")) == before[static_cast<std::size_t>(f)];
    QVERIFY2(same == (f < 10 || f >= 20), qPrintable(QString::number(f)));
  }
  o = io::readNpy(t.seq / "poses_o.npy").values<float>();
  for (int f = 0; f < 30; ++f) {
    const float dx = o[static_cast<std::size_t>(f) * 7 + 4] - oBefore[static_cast<std::size_t>(f) * 7 + 4];
    QVERIFY2(std::abs(dx - ((f >= 10 && f < 20) ? 0.02f : 0.0f)) < 1e-5, qPrintable(QString::number(f)));
    QCOMPARE(o[(30 + static_cast<std::size_t>(f)) * 7 + 4], oBefore[(30 + static_cast<std::size_t>(f)) * 7 + 4]);  // object 1 unmoved
  }
  QVERIFY(io::readFileBytes(t.seq / "poses_m.npy") == mBefore);
}

void TestRunLabels::missingPosesStopTheStage() {
  Tree t("run-labels-none");
  auto r = test::runCli({"run", qs(t.seq), "--stages", "labels"});
  QVERIFY(r.exitCode != 0);
  QVERIFY2(r.out.contains("object_pose_solver/poses_o.npy (run object-track)") && r.out.contains("hand_pose_solver/poses_m.npy (run hand-fit)"),
           qPrintable(r.err + r.out));
  // Objects without hands are not labels either: the stage names what is missing.
  t.placeTruth();
  fs::remove(t.seq / "processed/hand_pose_solver/poses_m.npy");
  r = test::runCli({"run", qs(t.seq), "--stages", "labels"});
  QVERIFY(r.exitCode != 0);
  QVERIFY2(r.out.contains("poses_m.npy (run hand-fit)") && !r.out.contains("run object-track"), qPrintable(r.err + r.out));
  QVERIFY(!fs::exists(t.seq / "poses_o.npy"));
  QVERIFY(!fs::exists(t.seq / t.serials().first().toStdString() / "label_000000.npz"));
  // A poses file of the wrong shape: named, nothing written.
  io::writeNpy(t.seq / "processed/hand_pose_solver/poses_m.npy", io::NpyArray::from<float>({2, 29, 51}, std::vector<float>(2 * 29 * 51, 0.f)));
  r = test::runCli({"run", qs(t.seq), "--stages", "labels"});
  QVERIFY(r.exitCode != 0);
  QVERIFY2(r.out.contains("poses_m.npy") && r.out.contains("shape"), qPrintable(r.out));
}

QTEST_GUILESS_MAIN(TestRunLabels)
#include "test_run_labels.moc"
