// `hocap export` on the annotated synthetic recording (fixture "annotated": synth_a after
// `hocap run --stages all`): every format exported once, then checked against the label files
// it came from. BOP poses read back into ours (label obj_poses, and world poses through the
// camera extrinsics) within 1e-6; every COCO box inside its image and every RLE decoding (in
// numpy, independently of ours) to its area and its seg_mask pixels; YOLO boxes in [0, 1]; the
// video opens in OpenCV with one frame per sequence frame; the HO-Cap copy loads as a sequence
// that `hocap info` accepts. Bad input exits 2 naming the file.
#include <QtTest>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <yaml-cpp/yaml.h>

#include "export/bop.h"
#include "export/coco_rle.h"
#include "io/annotation_files.h"
#include "io/npy.h"
#include "io/sequence.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace hocap;
using test::qs;

class TestExportCommand : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void bopRoundTripsIntoOurPoses();
  void cocoBoxesAndMasksMatchTheLabels();
  void yoloBoxesAreNormalised();
  void videoHasOneFramePerFrame();
  void hocapCopyLoadsAsASequence();
  void badInputExitsTwoNamingTheFile();

 private:
  fs::path seq_;
  io::Sequence sequence_;
  std::unique_ptr<test::TempDir> dir_;
  fs::path all_;  // `--format all` output
  nlohmann::json summary_;
};

namespace {

fs::path annotatedSequence() { return test::sequenceIn(fs::path(HOCAP_TEST_DATA) / "annotated_a"); }

// Independent of core/export/coco_rle: pycocotools' rleFrString in Python, the mask rebuilt in
// column-major (Fortran) order with numpy, compared with the label file's seg_mask.
const char* kCocoCheck = R"(
import json, sys, os
import numpy as np
out, seq = sys.argv[1], sys.argv[2]
doc = json.load(open(os.path.join(out, 'annotations.json')))
def runs(s):
    cnts, p = [], 0
    while p < len(s):
        x, k, more = 0, 0, True
        while more:
            c = ord(s[p]) - 48
            x |= (c & 0x1f) << (5 * k)
            more = bool(c & 0x20)
            p += 1; k += 1
            if not more and (c & 0x10): x |= -1 << (5 * k)
        if len(cnts) > 2: x += cnts[-2]
        cnts.append(x)
    return cnts
images = {im['id']: im for im in doc['images']}
cats = {c['id']: c for c in doc['categories']}
value_of = {}
for c in doc['categories']:
    if c['name'] == 'right_hand': value_of[c['id']] = 5
    elif c['name'] == 'left_hand': value_of[c['id']] = 6
obj_cats = [c['id'] for c in doc['categories'] if c.get('supercategory') == 'object']
for i, cid in enumerate(obj_cats): value_of[cid] = i + 1
checked, kp = 0, 0
seen = set()
for a in doc['annotations']:
    im = images[a['image_id']]
    W, H = im['width'], im['height']
    x, y, w, h = a['bbox']
    assert x >= 0 and y >= 0 and w > 0 and h > 0 and x + w <= W and y + h <= H, ('bbox', a['id'], a['bbox'])
    assert a['segmentation']['size'] == [H, W]
    c = runs(a['segmentation']['counts'])
    assert sum(c) == H * W, ('runs', a['id'])
    flat = np.zeros(H * W, np.uint8)
    at = 0
    for i, n in enumerate(c):
        if i % 2: flat[at:at + n] = 1
        at += n
    m = flat.reshape((W, H)).T  # column-major
    assert int(m.sum()) == a['area'], ('area', a['id'], int(m.sum()), a['area'])
    ys, xs = np.nonzero(m)
    assert [int(xs.min()), int(ys.min()), int(xs.max() - xs.min() + 1), int(ys.max() - ys.min() + 1)] == a['bbox'], ('tight', a['id'])
    label = np.load(os.path.join(seq, im['serial'], 'label_%06d.npz' % im['frame']))['seg_mask']
    assert np.array_equal(m.astype(bool), label == value_of[a['category_id']]), ('mask', a['id'])
    assert os.path.exists(os.path.join(out, im['file_name'])), im['file_name']
    assert a['iscrowd'] == 0
    if value_of[a['category_id']] >= 5:
        k = a['keypoints']
        assert len(k) == 63 and a['num_keypoints'] == sum(1 for v in k[2::3] if v > 0)
        for j in range(21):
            if k[3 * j + 2] > 0: assert 0 <= k[3 * j] < W and 0 <= k[3 * j + 1] < H
        kp += a['num_keypoints']
    seen.add((a['image_id'], value_of[a['category_id']]))
    checked += 1
# Every instance with visible pixels has an annotation, none without.
want = 0
for im in doc['images']:
    label = np.load(os.path.join(seq, im['serial'], 'label_%06d.npz' % im['frame']))['seg_mask']
    for v in [1, 2, 5, 6]:
        if (label == v).any():
            want += 1
            assert (im['id'], v) in seen, ('missing', im['file_name'], v)
assert want == checked, (want, checked)
hands = [c for c in doc['categories'] if c['name'] in ('right_hand', 'left_hand')]
assert len(hands) == 2 and all(len(c['keypoints']) == 21 and len(c['skeleton']) == 20 for c in hands)
print(json.dumps({'annotations': checked, 'images': len(doc['images']), 'keypoints': kp}))
)";

double poseError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) { return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff(); }

}  // namespace

void TestExportCommand::initTestCase() {
  seq_ = annotatedSequence();
  QVERIFY2(!seq_.empty() && fs::exists(seq_ / "poses_o.npy"), "fixture `annotated` missing: run ctest with -R to include fixture_annotated");
  const auto load = io::loadSequence(seq_);
  QVERIFY(load.sequence);
  sequence_ = *load.sequence;
  dir_ = std::make_unique<test::TempDir>("export-command");
  all_ = dir_->path() / "all";
  const auto r = test::runCli({"export", qs(seq_), "--format", "all", "--out", qs(all_), "--json"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
  summary_ = nlohmann::json::parse(r.out.toStdString());
  QCOMPARE(summary_["exports"].size(), std::size_t{5});
  for (const auto& e : summary_["exports"])
    qInfo("%s: %d images, %d instances, %d files, %.1f s", e["format"].get<std::string>().c_str(), e["images"].get<int>(), e["instances"].get<int>(),
          e["files"].get<int>(), e["seconds"].get<double>());
}

void TestExportCommand::bopRoundTripsIntoOurPoses() {
  const fs::path bop = all_ / "bop";
  const int N = sequence_.numFrames();
  const auto rootO = io::readNpy(seq_ / "poses_o.npy").values<float>();
  const auto scenes = nlohmann::json::parse(test::readText(bop / "scenes.json"));
  QCOMPARE(scenes["scenes"].size(), sequence_.realsense.size());
  const auto mapping = nlohmann::json::parse(test::readText(bop / "models/hocap_objects.json"));
  const auto info = nlohmann::json::parse(test::readText(bop / "models/models_info.json"));
  double labelErr = 0, worldErr = 0, camErr = 0;
  long visibOutsideFull = 0, visib = 0;
  int gts = 0;
  for (std::size_t c = 0; c < sequence_.realsense.size(); ++c) {
    const auto& cam = sequence_.realsense[c];
    const int sceneId = static_cast<int>(c) + 1;
    QCOMPARE(scenes["scenes"][c]["scene_id"].get<int>(), sceneId);
    QCOMPARE(scenes["scenes"][c]["serial"].get<std::string>(), cam.serial);
    const fs::path dir = exporting::bopSceneDir(bop, sceneId);
    const auto scene = exporting::readBopScene(dir);
    const auto gtInfo = nlohmann::json::parse(test::readText(dir / "scene_gt_info.json"));
    QCOMPARE(static_cast<int>(scene.gt.size()), N);
    for (int f = 0; f < N; ++f) {
      const auto label = io::readLabelFrame(sequence_.labelPath(cam.serial, f));
      const auto& bc = scene.cameras.at(f);
      QVERIFY((bc.K - cam.K).cwiseAbs().maxCoeff() < 1e-9);
      QVERIFY(bc.cam_from_world);
      camErr = std::max(camErr, poseError(*bc.cam_from_world, cam.world_from_cam->inverse()));
      const auto& list = scene.gt.at(f);
      QCOMPARE(list.size(), label.obj_poses.size());  // every object has a pose in the synthetic run
      for (std::size_t k = 0; k < list.size(); ++k) {
        QCOMPARE(list[k].obj_id, static_cast<int>(label.obj_class_inds[k]) + 1);
        QVERIFY(mapping.contains(std::to_string(list[k].obj_id)) && info.contains(std::to_string(list[k].obj_id)));
        Eigen::Isometry3d ours;
        ours.matrix() = label.obj_poses[k].cast<double>();
        labelErr = std::max(labelErr, poseError(list[k].cam_from_model, ours));
        const Eigen::Isometry3d world = bc.cam_from_world->inverse() * list[k].cam_from_model;
        worldErr = std::max(worldErr, poseError(world, io::poseFromXyzwT(rootO.data() + (k * static_cast<std::size_t>(N) + static_cast<std::size_t>(f)) * 7)));
        // Masks: files exist, counts agree, the visible pixels lie on the object rendered alone.
        char name[32];
        std::snprintf(name, sizeof name, "%06d_%06zu.png", f, k);
        const cv::Mat full = cv::imread((dir / "mask" / name).string(), cv::IMREAD_UNCHANGED);
        const cv::Mat vis = cv::imread((dir / "mask_visib" / name).string(), cv::IMREAD_UNCHANGED);
        QVERIFY(!full.empty() && !vis.empty());
        const auto& gi = gtInfo[std::to_string(f)][k];
        QCOMPARE(gi["px_count_all"].get<int>(), cv::countNonZero(full));
        QCOMPARE(gi["px_count_visib"].get<int>(), cv::countNonZero(vis));
        QCOMPARE(cv::countNonZero(vis), cv::countNonZero(label.seg_mask == static_cast<int>(k) + 1));
        const double fract = gi["visib_fract"].get<double>();
        QVERIFY(fract >= 0 && fract <= 1);
        const auto bv = gi["bbox_visib"].get<std::vector<int>>();
        if (bv[2] > 0) QVERIFY(bv[0] >= 0 && bv[1] >= 0 && bv[0] + bv[2] <= cam.width && bv[1] + bv[3] <= cam.height);
        visib += cv::countNonZero(vis);
        visibOutsideFull += cv::countNonZero(vis & ~full);
        ++gts;
      }
      QVERIFY(fs::exists(dir / "rgb" / (io::frameId(f) + ".jpg")));
      QVERIFY(fs::exists(dir / "depth" / (io::frameId(f) + ".png")));
    }
  }
  qInfo("BOP: %d poses; max |read - label| %.2e, |world - poses_o.npy| %.2e, |w2c - extrinsics| %.2e; %ld of %ld visible px outside the full mask",
        gts, labelErr, worldErr, camErr, visibOutsideFull, visib);
  QVERIFY(gts > 0);
  QVERIFY(labelErr < 1e-6);
  QVERIFY(worldErr < 1e-6);
  QVERIFY(camErr < 1e-9);
  QVERIFY(visibOutsideFull <= visib / 200);  // the same rasteriser at the label's (float) pose
  QVERIFY(fs::exists(bop / "camera.json") && fs::exists(bop / "README.txt"));
}

void TestExportCommand::cocoBoxesAndMasksMatchTheLabels() {
  const auto r = test::runPython(kCocoCheck, {qs(all_ / "coco"), qs(seq_)});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  const auto j = nlohmann::json::parse(r.out.toStdString());
  qInfo("COCO: %d annotations on %d images, %d keypoints, checked in numpy", j["annotations"].get<int>(), j["images"].get<int>(), j["keypoints"].get<int>());
  QCOMPARE(j["images"].get<int>(), sequence_.numFrames() * static_cast<int>(sequence_.realsense.size()));
  QVERIFY(j["annotations"].get<int>() > j["images"].get<int>());
  QVERIFY(j["keypoints"].get<int>() > 0);
  // Our own decoder agrees with the areas too.
  const auto doc = nlohmann::json::parse(test::readText(all_ / "coco/annotations.json"));
  for (const auto& a : doc["annotations"]) {
    exporting::CocoRle rle;
    rle.height = a["segmentation"]["size"][0].get<int>();
    rle.width = a["segmentation"]["size"][1].get<int>();
    rle.counts = exporting::decompressRleCounts(a["segmentation"]["counts"].get<std::string>());
    QCOMPARE(static_cast<long>(exporting::rleArea(rle)), a["area"].get<long>());
  }
}

void TestExportCommand::yoloBoxesAreNormalised() {
  const fs::path yolo = all_ / "yolo";
  const YAML::Node data = YAML::LoadFile((yolo / "data.yaml").string());
  const int nc = data["nc"].as<int>();
  QCOMPARE(nc, static_cast<int>(sequence_.objects.size()) + 2);
  QCOMPARE(data["names"][nc - 2].as<std::string>(), std::string("right_hand"));
  int files = 0, boxes = 0;
  for (const auto& e : fs::directory_iterator(yolo / "labels")) {
    ++files;
    QVERIFY(fs::exists(yolo / "images" / (e.path().stem().string() + ".jpg")));
    std::istringstream in(test::readText(e.path()));
    for (std::string line; std::getline(in, line);) {
      std::istringstream ls(line);
      int cls = -1;
      double v[4];
      QVERIFY2(static_cast<bool>(ls >> cls >> v[0] >> v[1] >> v[2] >> v[3]), qPrintable(QString::fromStdString(e.path().string() + ": " + line)));
      QVERIFY(cls >= 0 && cls < nc);
      for (double x : v) QVERIFY2(x >= 0 && x <= 1, qPrintable(QString::fromStdString(e.path().string() + ": " + line)));
      QVERIFY(v[2] > 0 && v[3] > 0);
      QVERIFY(v[0] - v[2] / 2 >= -1e-6 && v[0] + v[2] / 2 <= 1 + 1e-6 && v[1] - v[3] / 2 >= -1e-6 && v[1] + v[3] / 2 <= 1 + 1e-6);
      ++boxes;
    }
  }
  QCOMPARE(files, sequence_.numFrames() * static_cast<int>(sequence_.realsense.size()));
  QVERIFY(boxes > files);
  // One box against its mask: right hand of the first camera, frame 0.
  const auto& cam = sequence_.realsense.front();
  const auto label = io::readLabelFrame(sequence_.labelPath(cam.serial, 0));
  const cv::Rect want = cv::boundingRect(label.seg_mask == 5);
  if (want.area() > 0) {
    std::istringstream in(test::readText(yolo / "labels" / (cam.serial + "_000000.txt")));
    bool found = false;
    for (std::string line; std::getline(in, line);) {
      std::istringstream ls(line);
      int cls;
      double cx, cy, w, h;
      ls >> cls >> cx >> cy >> w >> h;
      if (cls != nc - 2) continue;
      found = true;
      QVERIFY(std::abs(cx * cam.width - (want.x + want.width / 2.0)) < 0.01 && std::abs(w * cam.width - want.width) < 0.01);
      QVERIFY(std::abs(cy * cam.height - (want.y + want.height / 2.0)) < 0.01 && std::abs(h * cam.height - want.height) < 0.01);
    }
    QVERIFY(found);
  }
}

void TestExportCommand::videoHasOneFramePerFrame() {
  const fs::path video = all_ / "video" / "video.mp4";
  QVERIFY(fs::exists(video));
  cv::VideoCapture cap(video.string());
  QVERIFY(cap.isOpened());
  const int views = static_cast<int>(sequence_.realsense.size()) + (sequence_.hololens ? 1 : 0);
  QCOMPARE(static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH)), 3 * 320);
  QCOMPARE(static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT)), (views + 2) / 3 * 240);
  int frames = 0;
  double meanGrey = 0;
  for (cv::Mat img; cap.read(img);) {
    ++frames;
    meanGrey += cv::mean(img)[1];
  }
  qInfo("video: %d frames (container says %.0f), %d views", frames, cap.get(cv::CAP_PROP_FRAME_COUNT), views);
  QCOMPARE(frames, sequence_.numFrames());
  QVERIFY(meanGrey / frames > 5);  // images, not black
  QVERIFY(std::none_of(fs::directory_iterator(all_ / "video"), fs::directory_iterator(), [](const fs::directory_entry& e) {
    return e.path().filename().string().find(".tmp.") != std::string::npos;
  }));
}

void TestExportCommand::hocapCopyLoadsAsASequence() {
  // The annotation alone (in the `all` export) and, with images, a copy `hocap info` accepts.
  const fs::path copy = test::sequenceIn(all_ / "hocap");
  QCOMPARE(copy.filename(), seq_.filename());
  for (const char* f : {"poses_o.npy", "poses_m.npy", "poses_pv.npy", "meta.yaml"})
    QVERIFY2(io::readFileBytes(copy / f) == io::readFileBytes(seq_ / f), f);
  for (const auto& cam : sequence_.realsense)
    for (int f : {0, 29}) QVERIFY(io::readFileBytes(copy / cam.serial / ("label_" + io::frameId(f) + ".npz")) == io::readFileBytes(sequence_.labelPath(cam.serial, f)));
  QVERIFY(!fs::exists(copy / "processed"));
  const auto load = io::loadSequence(copy);
  QVERIFY(load.sequence);
  for (const auto& p : load.problems) qWarning("%s: %s", p.file.c_str(), p.message.c_str());
  QVERIFY(load.problems.empty());
  QCOMPARE(load.sequence->realsense.size(), sequence_.realsense.size());

  const fs::path full = dir_->path() / "hocap-images";
  const auto r = test::runCli({"export", qs(seq_), "--format", "hocap", "--with-images", "--out", qs(full)});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
  QVERIFY2(r.out.startsWith("hocap: "), qPrintable(r.out));
  const auto info = test::runCli({"info", qs(test::sequenceIn(full)), "--json"});
  const auto j = nlohmann::json::parse(info.out.toStdString());
  for (const auto& p : j["problems"]) qWarning("info: %s: %s", p["file"].get<std::string>().c_str(), p["message"].get<std::string>().c_str());
  QVERIFY2(info.exitCode == 0, qPrintable(info.err));
  QVERIFY(j["annotations"].contains("poses_o.npy"));
}

void TestExportCommand::badInputExitsTwoNamingTheFile() {
  // No label files (the synthetic recording before `hocap run`): the first one is named.
  const fs::path raw = test::sequenceIn(fs::path(HOCAP_TEST_DATA) / "synth_a");
  const fs::path out = dir_->path() / "bad";
  auto r = test::runCli({"export", qs(raw), "--format", "coco", "--out", qs(out)});
  QCOMPARE(r.exitCode, 2);
  QVERIFY2(r.err.contains("label_000000.npz") && r.err.contains("--stages labels` first"), qPrintable(r.err));
  QVERIFY(!fs::exists(out));

  // --out below a file.
  test::writeText(dir_->path() / "a-file", "x");
  r = test::runCli({"export", qs(seq_), "--format", "yolo", "--out", qs(dir_->path() / "a-file" / "sub")});
  QCOMPARE(r.exitCode, 2);
  QVERIFY2(r.err.contains(qs(dir_->path() / "a-file")) && r.err.contains("is a file"), qPrintable(r.err));

  // Unknown format, missing sequence.
  r = test::runCli({"export", qs(seq_), "--format", "pascal", "--out", qs(out)});
  QCOMPARE(r.exitCode, 2);
  QVERIFY2(r.err.contains("pascal"), qPrintable(r.err));
  r = test::runCli({"export", qs(dir_->path() / "nowhere"), "--format", "bop", "--out", qs(out)});
  QCOMPARE(r.exitCode, 2);
  QVERIFY2(r.err.contains("nowhere"), qPrintable(r.err));

  // A damaged label file in a copy of the annotation: named, exit 2.
  const fs::path root = dir_->path() / "damaged";
  r = test::runCli({"export", qs(seq_), "--format", "hocap", "--out", qs(root)});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  const fs::path copy = test::sequenceIn(root);
  // Without its images: COCO names the first colour image it lacks.
  r = test::runCli({"export", qs(copy), "--format", "coco", "--out", qs(dir_->path() / "no-images")});
  QCOMPARE(r.exitCode, 2);
  QVERIFY2(r.err.contains(qs(copy / sequence_.realsense.front().serial / "color_000000.jpg")), qPrintable(r.err));
  // A missing label file: its image is left out, said once.
  fs::remove(copy / sequence_.realsense.back().serial / "label_000007.npz");
  r = test::runCli({"export", qs(copy), "--format", "bop", "--out", qs(dir_->path() / "one-missing"), "--json"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  QVERIFY2(r.err.contains("1 label files missing") && r.err.contains("label_000007.npz"), qPrintable(r.err));
  QCOMPARE(nlohmann::json::parse(r.out.toStdString())["exports"][0]["images"].get<int>(),
           sequence_.numFrames() * static_cast<int>(sequence_.realsense.size()) - 1);
  const fs::path broken = copy / sequence_.realsense.front().serial / "label_000003.npz";
  const auto bytes = io::readFileBytes(broken);
  test::writeText(broken, std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size() / 2));
  r = test::runCli({"export", qs(copy), "--format", "bop", "--out", qs(dir_->path() / "from-damaged")});
  QCOMPARE(r.exitCode, 2);
  QVERIFY2(r.err.contains(qs(broken)), qPrintable(r.err));

  // The root poses missing from the HO-Cap export's input: named, with what writes them.
  fs::remove(copy / "poses_m.npy");
  r = test::runCli({"export", qs(copy), "--format", "hocap", "--out", qs(dir_->path() / "from-damaged-2")});
  QCOMPARE(r.exitCode, 2);
  QVERIFY2(r.err.contains(qs(copy / "poses_m.npy")) && r.err.contains("--stages labels"), qPrintable(r.err));
}

QTEST_GUILESS_MAIN(TestExportCommand)
#include "test_export_command.moc"
