// `hocap eval` on synthetic recordings that went through every stage: the paper's table per
// stage against the ground truth, the same table against validation labels, the
// self-consistency signs finding an injected bad stretch, --against, the HTML report, and
// the errors a user gets for missing or malformed input.
#include <QtTest>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <set>

#include "eval/plot.h"
#include "geometry/pinhole_camera.h"
#include "io/npy.h"
#include "io/sequence.h"
#include "pipeline/annotation_scene.h"
#include "objects/object_registry.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace hocap;
using test::qs;

class TestEvalCommand : public QObject {
  Q_OBJECT
 private slots:
  void tableAgainstTruthDecreasesBelowThePaper();
  void validationLabelsMeasureTheSameWay();
  void selfConsistencyFindsTheBadStretch();
  void againstComparesFrameByFrame();
  void reportReferencesOnlyFilesThatExistAndAreNotBlank();
  void withoutTruthOnlySelfConsistency();
  void badInputNamesTheFile();
  void symmetricObjectsMeasuredUpToTheirSymmetry();
};

namespace {

fs::path annotated() { return test::sequenceIn(fs::path(HOCAP_TEST_DATA) / "annotated_a"); }

nlohmann::json evalJson(const QStringList& args) {
  const auto r = test::runCli(QStringList{"eval"} + args + QStringList{"--json"});
  if (r.exitCode != 0) qWarning("%s", qPrintable(r.err));
  [&] { QCOMPARE(r.exitCode, 0); }();
  return nlohmann::json::parse(r.out.toStdString());
}

double meanPx(const nlohmann::json& j, const char* stage, const char* track) { return j["stages"][stage][track]["mean_px"].get<double>(); }

}  // namespace

void TestEvalCommand::tableAgainstTruthDecreasesBelowThePaper() {
  const auto j = evalJson({qs(annotated())});
  QCOMPARE(j["reference"].get<std::string>(), std::string("ground truth"));
  for (const char* t : {"object", "left", "right"}) {
    qInfo("%s: initial %.2f, sdf %.2f, joint %.2f px", t, meanPx(j, "initial", t), meanPx(j, "sdf", t), meanPx(j, "joint", t));
    QVERIFY(j["stages"]["joint"][t]["n"].get<int>() > 100);
    QVERIFY(meanPx(j, "initial", t) > meanPx(j, "sdf", t));
    // The hands gain from the joint solve; the objects, tracked by object-track to what the
    // depth allows, must not lose (issue 26: within a hundredth of a pixel).
    if (std::string(t) == "object") QVERIFY(meanPx(j, "joint", t) <= meanPx(j, "sdf", t) + 0.01);
    else QVERIFY(meanPx(j, "sdf", t) > meanPx(j, "joint", t));
  }
  QVERIFY(meanPx(j, "joint", "object") < 3.42);
  QVERIFY(meanPx(j, "joint", "left") < 4.58);
  QVERIFY(meanPx(j, "joint", "right") < 3.82);
  // 3D: every object and hand measured; AUCs high, PCK rising with the threshold.
  QCOMPARE(j["objects"].size(), std::size_t(2));
  for (const auto& [id, o] : j["objects"].items()) {
    QVERIFY2(o["add_auc"].get<double>() > 90 && o["add_auc"].get<double>() <= 100, id.c_str());
    QVERIFY(o["adds_auc"].get<double>() >= o["add_auc"].get<double>() - 1e-9);
    QVERIFY(o["trans_mm_median"].get<double>() < 2.0);
  }
  for (const char* side : {"right", "left"}) {
    const auto& h = j["hands"][side];
    QVERIFY(h["mpjpe_mm"].get<double>() > 0 && h["mpjpe_mm"].get<double>() < 6);
    QVERIFY(h["pck"]["0.05"].get<double>() <= h["pck"]["0.10"].get<double>());
    QVERIFY(h["pck"]["0.10"].get<double>() <= h["pck"]["0.20"].get<double>());
    QVERIFY(j["hands_by_stage"]["initial"][side]["mpjpe_mm"].get<double>() > h["mpjpe_mm"].get<double>());
  }
  QVERIFY(j["penetration_mm"]["after"].get<double>() < j["penetration_mm"]["before"].get<double>());
}

void TestEvalCommand::validationLabelsMeasureTheSameWay() {
  // Labels made from the joint stage's own annotation (its joints and three points of each
  // object, projected): measured against them the joint stage is exact and the initial is not.
  const fs::path seq = annotated();
  const auto load = io::loadSequence(seq);
  const auto& s = *load.sequence;
  const auto poses = pipeline::readPosesFiles(s, seq / "processed/joint_pose_solver/poses_o.npy", "");
  const auto joints = io::readNpy(seq / "processed/joint_pose_solver/joints_3d.npy").asDoubles();
  const std::vector<Eigen::Vector3d> keypoints{{0, 0, 0}, {0.02, 0, 0}, {0, 0.02, 0.01}};
  nlohmann::json labels{{"object_keypoints", nlohmann::json::object()}, {"images", nlohmann::json::array()}};
  for (const auto& o : s.objects) labels["object_keypoints"][o.id] = {{0, 0, 0}, {0.02, 0, 0}, {0, 0.02, 0.01}};
  const int N = s.numFrames();
  for (int f = 0; f < N; f += 3)
    for (std::size_t v = 0; v < s.realsense.size(); v += 2) {
      const auto& c = s.realsense[v];
      const geometry::PinholeCamera cam{c.K, *c.world_from_cam, c.width, c.height};
      nlohmann::json img{{"serial", c.serial}, {"frame", f}, {"objects", nlohmann::json::object()}};
      for (std::size_t k = 0; k < s.objects.size(); ++k) {
        nlohmann::json pts = nlohmann::json::array();
        for (const auto& x : keypoints) {
          const auto p = cam.projectWorld(*poses.objects[k][static_cast<std::size_t>(f)] * x);
          pts.push_back({p->x(), p->y()});
        }
        img["objects"][s.objects[k].id] = pts;
      }
      for (int side = 0; side < 2; ++side) {
        nlohmann::json pts = nlohmann::json::array();
        for (int i = 0; i < 21; ++i) {
          const double* q = joints.data() + ((static_cast<std::size_t>(side) * N + f) * 21 + i) * 3;
          const auto p = cam.projectWorld(Eigen::Vector3d(q[0], q[1], q[2]));
          pts.push_back(i % 5 == 4 ? nlohmann::json(nullptr) : nlohmann::json{p->x(), p->y()});  // some joints unlabelled
        }
        img[side == 0 ? "right" : "left"] = pts;
      }
      labels["images"].push_back(img);
    }
  test::TempDir dir("eval-labels");
  const fs::path file = dir.path() / "labels.json";
  test::writeText(file, labels.dump());
  const auto j = evalJson({qs(seq), "--labels", qs(file)});
  QCOMPARE(j["reference"].get<std::string>(), file.string());
  QCOMPARE(j["labelled_images"].get<std::size_t>(), labels["images"].size());
  for (const char* t : {"object", "left", "right"}) {
    qInfo("against labels, %s: initial %.3f, joint %.4f px (n %d)", t, meanPx(j, "initial", t), meanPx(j, "joint", t), j["stages"]["joint"][t]["n"].get<int>());
    QVERIFY(meanPx(j, "joint", t) < 0.01);
    QVERIFY(meanPx(j, "initial", t) > 0.1);
  }
  // 10 frames x 4 views, 17 of 21 joints labelled (4, 9, 14, 19 left out).
  QCOMPARE(j["stages"]["joint"]["right"]["n"].get<int>(), 10 * 4 * 17);
  QVERIFY(j["hands"]["right"]["pck"]["0.05"].get<double>() > 0.999);
}

void TestEvalCommand::selfConsistencyFindsTheBadStretch() {
  // bad_a: 60 frames whose simulated detectors fail badly in frames 30..37.
  const fs::path seq = test::sequenceIn(fs::path(HOCAP_TEST_DATA) / "bad_a");
  const auto j = evalJson({qs(seq)});
  const auto& worst = j["self_consistency"]["worst_frames"];
  std::set<int> top;
  for (std::size_t i = 0; i < 8; ++i) top.insert(worst[i]["frame"].get<int>());
  QString list;
  for (const int f : top) list += QString::number(f) + " ";
  qInfo("worst 8 frames: %s", qPrintable(list));
  QCOMPARE(top, (std::set<int>{30, 31, 32, 33, 34, 35, 36, 37}));
  std::set<int> flagged;
  for (const auto& f : j["self_consistency"]["flagged"]) flagged.insert(f.get<int>());
  for (int f = 30; f < 38; ++f) QVERIFY2(flagged.count(f), qPrintable(QString("frame %1 not flagged").arg(f)));
  QVERIFY(j["calibration"]["suspects"].empty());
}

void TestEvalCommand::againstComparesFrameByFrame() {
  const fs::path seq = annotated();
  // The root poses the labels stage wrote are the joint stage's: no difference anywhere.
  const auto same = evalJson({qs(seq), "--against", qs(seq)});
  for (const double d : same["against"]["frame_difference_mm"]) QVERIFY(d < 1e-3);
  // Against the ground truth the difference is the annotation's error, frame by frame.
  const auto truth = evalJson({qs(seq), "--against", qs(seq / "ground_truth")});
  const auto& a = truth["against"];
  QCOMPARE(a["frame_difference_mm"].size(), std::size_t(30));
  double mpjpe = a["tracks"]["right"]["mpjpe_mm"]["mean"].get<double>();
  qInfo("against the truth: right MPJPE %.2f mm (eval: %.2f)", mpjpe, truth["hands"]["right"]["mpjpe_mm"].get<double>());
  QVERIFY(std::abs(mpjpe - truth["hands"]["right"]["mpjpe_mm"].get<double>()) < 0.5);
  QVERIFY(a["worst_frames"][0]["difference_mm"].get<double>() >= a["worst_frames"][1]["difference_mm"].get<double>());
}

void TestEvalCommand::reportReferencesOnlyFilesThatExistAndAreNotBlank() {
  test::TempDir dir("eval-report");
  const auto r = test::runCli({"eval", qs(annotated()), "--report", qs(dir.path() / "report"), "--against", qs(annotated() / "ground_truth")});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  const std::string page = test::readText(dir.path() / "report" / "index.html");
  const std::regex src("src=\"([^\"]+)\"");
  int images = 0;
  for (auto it = std::sregex_iterator(page.begin(), page.end(), src); it != std::sregex_iterator(); ++it) {
    const fs::path file = dir.path() / "report" / (*it)[1].str();
    QVERIFY2(fs::exists(file), file.c_str());
    const cv::Mat png = cv::imread(file.string(), cv::IMREAD_COLOR);
    QVERIFY2(!png.empty(), file.c_str());
    QVERIFY2(eval::nonBackgroundFraction(png) > 0.01, file.c_str());
    ++images;
  }
  // Histograms of 3 tracks, error over time of 2 objects and 2 hands, the worst frames, the
  // self-consistency signs and score, the comparison.
  QVERIFY2(images >= 3 + 4 + 1 + 2 + 1, qPrintable(QString::number(images)));
  QVERIFY(page.find("worst_frames.png") != std::string::npos);
  QVERIFY(page.find("Jointly refined") != std::string::npos);
}

void TestEvalCommand::withoutTruthOnlySelfConsistency() {
  test::TempDir dir("eval-notruth");
  const fs::path root = test::copyTree(fs::path(HOCAP_TEST_DATA) / "annotated_a", dir.path() / "root");
  const fs::path seq = test::sequenceIn(root);
  fs::remove_all(seq / "ground_truth");
  const auto j = evalJson({qs(seq)});
  QVERIFY(!j.contains("stages"));
  QCOMPARE(j["judged"].get<std::string>(), std::string("joint"));
  QCOMPARE(j["self_consistency"]["score"].size(), std::size_t(30));
  QVERIFY(j["self_consistency"]["per_frame"].contains("joint_reprojection"));
  QVERIFY(j["self_consistency"]["per_frame"].contains("sdf_residual"));
  QCOMPARE(j["calibration"]["cameras"].size(), std::size_t(8));
  for (const auto& c : j["calibration"]["cameras"]) QVERIFY(std::abs(c["plane_offset_mm"].get<double>()) < 2.0);
}

void TestEvalCommand::badInputNamesTheFile() {
  test::TempDir dir("eval-bad");
  const fs::path bad = dir.path() / "labels.json";
  test::writeText(bad, R"({"images": [{"serial": "nope", "frame": 0}]})");
  auto r = test::runCli({"eval", qs(annotated()), "--labels", qs(bad)});
  QCOMPARE(r.exitCode, 2);
  QVERIFY2(r.err.contains(qs(bad)) && r.err.contains("nope"), qPrintable(r.err));
  test::writeText(bad, "{ not json");
  r = test::runCli({"eval", qs(annotated()), "--labels", qs(bad)});
  QCOMPARE(r.exitCode, 2);
  QVERIFY2(r.err.contains(qs(bad)), qPrintable(r.err));
  // A tree before any pipeline run: nothing to judge.
  const fs::path root = test::copyTree(fs::path(HOCAP_TEST_DATA) / "synth_a", dir.path() / "raw");
  const fs::path seq = test::sequenceIn(root);
  for (const char* folder : {"object_pose_solver", "hand_pose_solver", "joint_pose_solver"}) fs::remove_all(seq / "processed" / folder);
  fs::remove(seq / "poses_o.npy");
  fs::remove(seq / "poses_m.npy");
  r = test::runCli({"eval", qs(seq)});
  QCOMPARE(r.exitCode, 2);
  QVERIFY2(r.err.contains("processed") && r.err.contains("hocap run"), qPrintable(r.err));
}

// With object 0 registered as continuous about z, its rotation error is taken up to that
// symmetry (never more than the literal one) and its ADD(-S) is ADD-S; object 1 keeps ADD. A
// registry that is not SQLite stops the evaluation with its name.
void TestEvalCommand::symmetricObjectsMeasuredUpToTheirSymmetry() {
  test::TempDir dir("eval-symmetry");
  const auto s = *io::loadSequence(annotated()).sequence;
  const auto registry = dir.path() / "objects.sqlite";
  {
    objects::ObjectRegistry reg(registry);
    const auto& id = s.objects[0].id;
    auto r = reg.find(id);
    if (!r) r = reg.add({id, id, {}, s.objects[0].cleaned_mesh, {}, {}, 1.0, {}, {}});
    r->symmetry = objects::parseSymmetry("continuous:z");
    reg.update(*r);
  }
  const QByteArray old = qgetenv("HOCAP_REGISTRY");
  qputenv("HOCAP_REGISTRY", qs(dir.path() / "none.sqlite").toUtf8());
  const auto literal = evalJson({qs(annotated())});
  qputenv("HOCAP_REGISTRY", qs(registry).toUtf8());
  const auto symmetric = evalJson({qs(annotated())});
  test::writeText(dir.path() / "junk.sqlite", std::string(4096, 'j'));
  qputenv("HOCAP_REGISTRY", qs(dir.path() / "junk.sqlite").toUtf8());
  const auto junk = test::runCli({"eval", qs(annotated()), "--json"});
  if (old.isEmpty()) qunsetenv("HOCAP_REGISTRY");
  else qputenv("HOCAP_REGISTRY", old);

  const auto& bottle = symmetric["objects"][s.objects[0].id];
  const auto& other = symmetric["objects"][s.objects[1].id];
  QCOMPARE(bottle["symmetry"].get<std::string>(), std::string("continuous:z"));
  QCOMPARE(other["symmetry"].get<std::string>(), std::string("none"));
  QCOMPARE(bottle["add(-s)_auc"].get<double>(), bottle["adds_auc"].get<double>());
  QCOMPARE(other["add(-s)_auc"].get<double>(), other["add_auc"].get<double>());
  QCOMPARE(literal["objects"][s.objects[0].id]["add(-s)_auc"].get<double>(), literal["objects"][s.objects[0].id]["add_auc"].get<double>());
  const double symRot = bottle["rot_deg_median"].get<double>(), litRot = literal["objects"][s.objects[0].id]["rot_deg_median"].get<double>();
  qInfo("object %s rotation error: %.3f deg literal, %.3f deg up to z", s.objects[0].id.c_str(), litRot, symRot);
  QVERIFY(symRot < litRot);  // the tracker's error about z no longer counts
  QCOMPARE(other["rot_deg_median"].get<double>(), literal["objects"][s.objects[1].id]["rot_deg_median"].get<double>());
  QCOMPARE(junk.exitCode, 2);
  QVERIFY2(junk.err.contains("junk.sqlite"), qPrintable(junk.err));
}

QTEST_GUILESS_MAIN(TestEvalCommand)
#include "test_eval_command.moc"
