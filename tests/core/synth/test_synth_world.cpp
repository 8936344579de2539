// `hocap synth` recordings, written once per test run by the fixture: valid HO-Cap sequences,
// deterministic, with ground truth the depth agrees with, files numpy reads, and a stand-in
// hand whose MANO pickle reproduces the ground-truth joints through our loader.
#include <Eigen/Geometry>
#include <QtTest>
#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "geometry/depth_points.h"
#include "hands/mano_files.h"
#include "io/annotation_files.h"
#include "io/calibration.h"
#include "io/image_io.h"
#include "io/mesh_io.h"
#include "io/sequence.h"
#include "test_support.h"

using namespace hocap;

class TestSynthWorld : public QObject {
  Q_OBJECT
 private slots:
  void infoFindsNoProblem();
  void sameSeedSameBytes();
  void fusedCloudLiesOnGroundTruth_data();
  void fusedCloudLiesOnGroundTruth();
  void everyViewSeesAnObject();
  void numpyReadsEveryFile();
  void standinHandReproducesGroundTruthJoints();
  void toolkitRecipeProjectsOntoMasks();
};

static std::filesystem::path root(const char* name) { return std::filesystem::path(HOCAP_TEST_DATA) / name; }

void TestSynthWorld::infoFindsNoProblem() {
  for (const char* name : {"synth_a", "synth_clean"}) {
    const auto r = test::runCli({"info", QString::fromStdString(test::sequenceIn(root(name)).string())});
    QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
  }
}

void TestSynthWorld::sameSeedSameBytes() {
  const auto a = root("synth_a"), b = root("synth_b");
  int files = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(a)) {
    if (!e.is_regular_file()) continue;
    const auto rel = std::filesystem::relative(e.path(), a);
    QVERIFY2(std::filesystem::exists(b / rel), qPrintable(QString::fromStdString(rel.string())));
    QVERIFY2(test::readText(e.path()) == test::readText(b / rel), qPrintable(QString::fromStdString(rel.string())));
    ++files;
  }
  QVERIFY(files > 1000);
}

void TestSynthWorld::fusedCloudLiesOnGroundTruth_data() {
  QTest::addColumn<QString>("name");
  QTest::addColumn<double>("limitMm");
  QTest::newRow("clean") << "synth_clean" << 1.0;
  QTest::newRow("realistic") << "synth_a" << 5.0;
}

void TestSynthWorld::fusedCloudLiesOnGroundTruth() {
  QFETCH(QString, name);
  QFETCH(double, limitMm);
  const auto seq = io::loadSequence(test::sequenceIn(root(name.toLatin1().constData())));
  QVERIFY(seq.sequence && seq.problems.empty());
  const auto& s = *seq.sequence;
  const auto poses = io::readPosesO(s.folder / "ground_truth" / "poses_o.npy").values<float>();
  const int frame = s.numFrames() / 2;
  for (std::size_t k = 0; k < s.objects.size(); ++k) {
    std::vector<cv::Mat> depth, mask;
    std::vector<geometry::DepthView> views;
    for (const auto& cam : s.realsense) {
      depth.push_back(io::readDepthImage(s.depthPath(cam.serial, frame)));
      mask.push_back(io::readMaskImage(s.folder / "ground_truth" / "masks" / cam.serial / ("mask_" + io::frameId(frame) + ".png")));
    }
    for (std::size_t v = 0; v < s.realsense.size(); ++v) {
      geometry::PinholeCamera c{s.realsense[v].K, *s.realsense[v].world_from_cam, s.realsense[v].width, s.realsense[v].height};
      // Erode: edge pixels mix surfaces in any real sensor; the claim is about the surface.
      cv::Mat m = mask[v] == static_cast<int>(k + 1);
      cv::erode(m, m, cv::Mat());
      mask[v] = m;
      views.push_back({&depth[v], &mask[v], 255, c});
    }
    const auto cloud = geometry::fuseViews(views, 0.0, std::nullopt);
    QVERIFY2(cloud.size() > 200, qPrintable(QString::number(cloud.size())));
    const auto mesh = io::loadMesh(s.objects[k].cleaned_mesh);
    const float* p = poses.data() + (k * static_cast<std::size_t>(s.numFrames()) + frame) * 7;
    const Eigen::Isometry3d objectFromWorld = io::poseFromXyzwT(p).inverse();
    // Point-to-triangle distances of a sample, brute force over the mesh.
    std::vector<double> dist;
    for (std::size_t i = 0; i < cloud.size(); i += std::max<std::size_t>(1, cloud.size() / 400)) {
      const Eigen::Vector3d q = objectFromWorld * cloud[i].cast<double>();
      double best = 1e9;
      for (const auto& f : mesh.faces) {
        const Eigen::Vector3d a = mesh.vertices[static_cast<std::size_t>(f[0])].cast<double>(), b = mesh.vertices[static_cast<std::size_t>(f[1])].cast<double>(),
                              c = mesh.vertices[static_cast<std::size_t>(f[2])].cast<double>();
        const Eigen::Vector3d n = (b - a).cross(c - a);
        if (n.norm() < 1e-15) continue;
        const Eigen::Vector3d nn = n.normalized();
        const Eigen::Vector3d proj = q - nn.dot(q - a) * nn;
        // Inside the triangle: the plane distance; else the nearest edge.
        const double d0 = (b - a).cross(proj - a).dot(nn), d1 = (c - b).cross(proj - b).dot(nn), d2 = (a - c).cross(proj - c).dot(nn);
        double d;
        if (d0 >= 0 && d1 >= 0 && d2 >= 0) {
          d = std::abs(nn.dot(q - a));
        } else {
          auto seg = [&](const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
            const double t = std::clamp((q - x).dot(y - x) / (y - x).squaredNorm(), 0.0, 1.0);
            return (q - (x + t * (y - x))).norm();
          };
          d = std::min({seg(a, b), seg(b, c), seg(c, a)});
        }
        best = std::min(best, d);
      }
      dist.push_back(best);
    }
    std::nth_element(dist.begin(), dist.begin() + static_cast<std::ptrdiff_t>(dist.size() / 2), dist.end());
    const double median = dist[dist.size() / 2] * 1000;
    QVERIFY2(median < limitMm, qPrintable(QString("object %1: median %2 mm").arg(k).arg(median)));
  }
}

void TestSynthWorld::everyViewSeesAnObject() {
  const auto seq = io::loadSequence(test::sequenceIn(root("synth_a"))).sequence;
  for (const auto& cam : seq->realsense) {
    int seen = 0;
    for (int f = 0; f < seq->numFrames(); ++f) {
      const cv::Mat m = io::readMaskImage(seq->folder / "ground_truth" / "masks" / cam.serial / ("mask_" + io::frameId(f) + ".png"));
      const cv::Mat objects = (m >= 1) & (m <= 4);
      seen += cv::countNonZero(objects) > 100;
    }
    QVERIFY2(2 * seen >= seq->numFrames(), qPrintable(QString::fromStdString(cam.serial) + ": " + QString::number(seen)));
  }
}

void TestSynthWorld::numpyReadsEveryFile() {
  const auto seq = test::sequenceIn(root("synth_a"));
  const auto r = test::runPython(R"(
import sys, glob, json, os, numpy as np
from PIL import Image
s = sys.argv[1]
import yaml
meta = yaml.safe_load(open(s + '/meta.yaml'))
N, K, serials = meta['num_frames'], len(meta['object_ids']), meta['realsense']['serials']
assert all(isinstance(x, str) for x in serials) and serials[1] == '043422252387'
g = s + '/ground_truth/'
def check(path, shape, dtype=np.float32):
  a = np.load(path); assert a.shape == shape and a.dtype == dtype, (path, a.shape, a.dtype)
  return a
check(g + 'poses_o.npy', (K, N, 7)); check(g + 'poses_m.npy', (2, N, 51)); j = check(g + 'hand_joints_3d.npy', (2, N, 21, 3))
check(g + 'poses_pv.npy', (N, 7)); check(s + '/holo_pv_poses_raw.npy', (N, 7))
q = np.load(g + 'poses_o.npy')[..., :4]; assert np.allclose(np.linalg.norm(q, axis=-1), 1, atol=1e-5)
assert (j > -1).any() and np.isfinite(j).all()
z = np.load(s + '/processed/hand_detection/mp_handmarks_results.npz')
assert sorted(z.files) == sorted(serials)
for k in z.files: assert z[k].shape == (2, N, 21, 2) and z[k].dtype == np.int64
assert (z[serials[0]] >= 0).any()
for o in meta['object_ids']:
  for c in serials:
    files = sorted(glob.glob('%s/processed/fd_pose_solver/%s/ob_in_cam/%s/*.txt' % (s, o, c)))
    assert len(files) == N, (o, c, len(files))
    for f in files[:3]: assert np.loadtxt(f).shape == (7,)
for c in serials:
  m = np.array(Image.open('%s/processed/segmentation/sam2/%s/mask/mask_000000.png' % (s, c)))
  assert m.shape == (480, 640) and m.dtype == np.uint8 and m.max() <= K
  gm = np.array(Image.open('%s/ground_truth/masks/%s/mask_000000.png' % (s, c)))
  assert gm.shape == (480, 640) and set(np.unique(gm)) <= {0, 1, 2, 3, 4, 5, 6}
  d = np.array(Image.open('%s/%s/depth_000000.png' % (s, c)))
  assert d.shape == (480, 640) and d.max() > 300
p = json.load(open(s + '/processed/studio/prompts.json'))
assert sorted(p['objects']) == sorted(meta['object_ids'])
for o, prompts in p['objects'].items():
  assert prompts[0]['frame'] == 0 and len(prompts[0]['points']) == 2 and all(pt[2] == 1 for pt in prompts[0]['points'])
print('ok'))", {QString::fromStdString(seq.string())});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
}

void TestSynthWorld::standinHandReproducesGroundTruthJoints() {
  const auto r = root("synth_a");
  const auto seq = io::loadSequence(test::sequenceIn(r)).sequence;
  const auto poses = io::readPosesM(seq->folder / "ground_truth" / "poses_m.npy").values<float>();
  const auto joints = io::readNpy(seq->folder / "ground_truth" / "hand_joints_3d.npy").values<float>();
  std::array<double, 10> betas{};
  std::copy(seq->betas.begin(), seq->betas.end(), betas.begin());
  const int N = seq->numFrames();
  for (int s = 0; s < 2; ++s) {
    const auto side = s == 0 ? hands::HandSide::Right : hands::HandSide::Left;
    const auto model = hands::loadManoModelFor(side, {}, r);  // <root>/mano_models/
    double worst = 0;
    for (int f = 0; f < N; f += 7) {
      Eigen::Matrix<double, 51, 1> p;
      for (int k = 0; k < 51; ++k) p[k] = poses[(static_cast<std::size_t>(s) * N + f) * 51 + k];
      const auto out = hands::forward(model, p, betas);
      for (int j = 0; j < 21; ++j)
        for (int k = 0; k < 3; ++k)
          worst = std::max(worst, std::abs(out.joints21(j, k) - joints[((static_cast<std::size_t>(s) * N + f) * 21 + j) * 3 + k]));
    }
    // poses_m is float32, as in HO-Cap: the joints agree to float precision.
    QVERIFY2(worst < 2e-5, qPrintable(QString::number(worst)));
  }
}

// The HO-Cap toolkit's own recipe, in numpy: K from the intrinsics YAML, camera_to_world =
// inv(tag_1) @ camera_to_master, poses_o as xyzw quaternions (scipy's order). Object vertices
// projected with it land on the object's pixels of the ground-truth mask.
void TestSynthWorld::toolkitRecipeProjectsOntoMasks() {
  const auto seq = test::sequenceIn(root("synth_clean"));
  const auto r = test::runPython(R"(
import sys, yaml, numpy as np
from PIL import Image
from scipy.spatial.transform import Rotation
s = sys.argv[1]; root = s + '/../..'
meta = yaml.safe_load(open(s + '/meta.yaml'))
ex = yaml.safe_load(open(root + '/calibration/extrinsics/' + meta['extrinsics']))['extrinsics']
mat = lambda v: np.vstack([np.array(v, np.float64).reshape(3, 4), [0, 0, 0, 1]])
tag1_inv = np.linalg.inv(mat(ex['tag_1']))
poses = np.load(s + '/ground_truth/poses_o.npy')
worst = 1.0
for k, obj in enumerate(meta['object_ids']):
  v = np.array([[float(x) for x in l.split()[1:4]] for l in open(root + '/models/%s/cleaned_mesh_10000.obj' % obj) if l.startswith('v ')])
  for f in (0, meta['num_frames'] - 1):
    q = poses[k, f]
    world = Rotation.from_quat(q[:4]).apply(v) + q[4:]
    for serial in meta['realsense']['serials']:
      c = yaml.safe_load(open(root + '/calibration/intrinsics/%s.yaml' % serial))['color']
      K = np.array([[c['fx'], 0, c['ppx']], [0, c['fy'], c['ppy']], [0, 0, 1]])
      P = K @ np.linalg.inv(tag1_inv @ mat(ex[serial]))[:3]
      h = (P @ np.c_[world, np.ones(len(world))].T).T
      uv = np.round(h[:, :2] / h[:, 2:]).astype(int)
      inside = (uv[:, 0] >= 0) & (uv[:, 0] < 640) & (uv[:, 1] >= 0) & (uv[:, 1] < 480)
      if inside.sum() < 50: continue
      m = np.array(Image.open('%s/ground_truth/masks/%s/mask_%06d.png' % (s, serial, f)))
      # Silhouette vertices fall half a pixel either side of the edge: look in a 3x3 window.
      pad = np.pad(m, 1)
      win = np.stack([pad[1 + dy:481 + dy, 1 + dx:641 + dx] for dy in (-1, 0, 1) for dx in (-1, 0, 1)])
      lab = win.max(axis=0)[uv[inside, 1], uv[inside, 0]]
      lab_own = (win == k + 1).any(axis=0)[uv[inside, 1], uv[inside, 0]]
      # Where another object or a hand covers it, the mask shows the occluder instead.
      hit = np.mean(lab != 0)
      own = np.mean(lab_own)
      worst = min(worst, hit)
      assert own > 0.3, (obj, f, serial, own)
assert worst > 0.97, worst
print('ok', worst))", {QString::fromStdString(seq.string())});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
}

QTEST_GUILESS_MAIN(TestSynthWorld)
#include "test_synth_world.moc"
