// object-track at the sensors' limit (issue 26), on the fixture's 60-frame recordings with
// realistic noise (seed 11, two objects, right hand): the plain one and the four hard cases of
// `hocap synth --hard-case` on object 0. On the plain one the depth decides, not object-init's
// estimate (median <= 0.15 deg and 0.35 mm, p90 <= 0.5 deg); on each hard case no frame above
// 5 deg and a median <= 0.5 deg. Every case is checked to be what it says (the fast turn turns
// fast, the object leaves the view), and quality.json says which start won per frame. A frame
// whose masks are wrong is never annotated with a pose fitted to the wrong points.
#include <QtTest>
#include <nlohmann/json.hpp>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "geometry/se3.h"
#include "io/annotation_files.h"
#include "io/pose_text.h"
#include "io/sequence.h"
#include "test_support.h"

using namespace hocap;
using test::qs;

class TestObjectTrackHardCases : public QObject {
  Q_OBJECT
 private slots:
  void plainRecordingAtTheDepthsLimit();
  void jointNoWorseThanObjectTrack();
  void hardCases_data();
  void hardCases();
  void qualitySaysWhichStartWon();
  void wrongMaskIsRefusedNotAnnotated();
};

namespace {

namespace fs = std::filesystem;

fs::path recording(const std::string& hardCase) { return test::sequenceIn(fs::path(HOCAP_TEST_DATA) / ("hard_" + hardCase)); }

struct Figures {
  double medianDeg = 0, p90Deg = 0, maxDeg = 0, medianMm = 0;
  int frames = 0;  // with both an estimate and ground truth
};

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::floor(q * static_cast<double>(v.size() - 1)))];
}

// Object k of a stage's result (object-track's by default) against ground truth; frames left
// unset (-1) are not annotated and so not counted (the issue: "no flip kept").
Figures figures(const fs::path& seq, int k, const std::string& folder = "object_pose_solver") {
  const auto gt = io::readPosesO(seq / "ground_truth/poses_o.npy");
  const auto est = io::readPosesO(seq / "processed" / folder / "poses_o.npy");
  const auto g = gt.values<float>(), e = est.values<float>();
  const std::size_t N = gt.shape[1];
  std::vector<double> deg, mm;
  for (std::size_t f = 0; f < N; ++f) {
    const float* a = e.data() + (static_cast<std::size_t>(k) * N + f) * 7;
    const float* b = g.data() + (static_cast<std::size_t>(k) * N + f) * 7;
    if (io::isUnsetPose(a) || io::isUnsetPose(b)) continue;
    const auto A = io::poseFromXyzwT(a), B = io::poseFromXyzwT(b);
    deg.push_back(geometry::rotationAngle(A.linear(), B.linear()) * 180 / M_PI);
    mm.push_back((A.translation() - B.translation()).norm() * 1000);
  }
  Figures out;
  out.frames = static_cast<int>(deg.size());
  if (deg.empty()) return out;
  out.medianDeg = quantile(deg, 0.5);
  out.p90Deg = quantile(deg, 0.9);
  out.maxDeg = quantile(deg, 1.0);
  out.medianMm = quantile(mm, 0.5);
  return out;
}

void report(const char* what, int k, const Figures& f) {
  qInfo("%s, object %d: rotation median %.3f p90 %.3f max %.2f deg, translation median %.2f mm (%d frames)", what, k, f.medianDeg, f.p90Deg,
        f.maxDeg, f.medianMm, f.frames);
}

double largestTurnDeg(const fs::path& seq, int k) {
  const auto gt = io::readPosesO(seq / "ground_truth/poses_o.npy");
  const auto g = gt.values<float>();
  const std::size_t N = gt.shape[1];
  double most = 0;
  for (std::size_t f = 1; f < N; ++f) {
    const auto a = io::poseFromXyzwT(g.data() + (static_cast<std::size_t>(k) * N + f - 1) * 7);
    const auto b = io::poseFromXyzwT(g.data() + (static_cast<std::size_t>(k) * N + f) * 7);
    most = std::max(most, geometry::rotationAngle(a.linear(), b.linear()) * 180 / M_PI);
  }
  return most;
}

nlohmann::json runJson(const fs::path& seq) { return nlohmann::json::parse(test::readText(seq / "processed/object_pose_solver/run.json")); }

bool failedWith(const nlohmann::json& run, const std::string& track, const std::string& words) {
  for (const auto& f : run["failures"])
    if (f["track"] == track && f["reason"].get<std::string>().find(words) != std::string::npos) return true;
  return false;
}

}  // namespace

void TestObjectTrackHardCases::plainRecordingAtTheDepthsLimit() {
  const auto seq = recording("none");
  for (int k = 0; k < 2; ++k) {
    const auto f = figures(seq, k);
    report("plain", k, f);
    QCOMPARE(f.frames, 60);
    QVERIFY2(f.medianDeg <= 0.15, qPrintable(QString::number(f.medianDeg)));
    QVERIFY2(f.medianMm <= 0.35, qPrintable(QString::number(f.medianMm)));
    QVERIFY2(f.p90Deg <= 0.5, qPrintable(QString::number(f.p90Deg)));
  }
}

void TestObjectTrackHardCases::jointNoWorseThanObjectTrack() {
  // The joint stage's ties are to object-track's poses: with those at the depth's limit, the
  // hands must not pull the objects off them (within a hundredth of a degree and a millimetre).
  const auto seq = recording("none");
  for (int k = 0; k < 2; ++k) {
    const auto track = figures(seq, k), joint = figures(seq, k, "joint_pose_solver");
    report("joint", k, joint);
    QCOMPARE(joint.frames, 60);
    QVERIFY2(joint.medianDeg <= track.medianDeg + 0.01, qPrintable(QString::number(joint.medianDeg)));
    QVERIFY2(joint.medianMm <= track.medianMm + 0.01, qPrintable(QString::number(joint.medianMm)));
    QVERIFY2(joint.p90Deg <= track.p90Deg + 0.01, qPrintable(QString::number(joint.p90Deg)));
  }
}

void TestObjectTrackHardCases::hardCases_data() {
  QTest::addColumn<QString>("name");
  for (const char* c : {"fast-turn", "thin", "occluded", "leave-view"}) QTest::newRow(c) << QString(c);
}

void TestObjectTrackHardCases::hardCases() {
  QFETCH(QString, name);
  const auto seq = recording(name.toStdString());
  const auto s = *io::loadSequence(seq).sequence;
  const auto run = runJson(seq);
  const auto quality = nlohmann::json::parse(test::readText(seq / "processed/object_pose_solver/quality.json"));
  const auto& points = quality["tracks"][s.objects[0].id]["points"];
  // The case is what it says.
  if (name == "fast-turn") {
    QVERIFY2(largestTurnDeg(seq, 0) > 5, qPrintable(QString::number(largestTurnDeg(seq, 0))));
  } else if (name == "thin") {
    const auto mesh = test::readText(s.objects[0].cleaned_mesh);
    double lo = 1, hi = -1;  // z extent of the plate's mesh
    std::istringstream in(mesh);
    for (std::string line; std::getline(in, line);) {
      double x, y, z;
      if (std::sscanf(line.c_str(), "v %lf %lf %lf", &x, &y, &z) == 3) lo = std::min(lo, z), hi = std::max(hi, z);
    }
    QVERIFY2(hi - lo < 0.01, qPrintable(QString::number(hi - lo)));
  } else if (name == "occluded") {
    // Hidden for a stretch: there, more than half of the usual points gone.
    std::vector<double> counts;
    for (const auto& p : points)
      if (!p.is_null()) counts.push_back(p.get<double>());
    QVERIFY(!counts.empty());
    QVERIFY2(quantile(counts, 0.0) < 0.5 * quantile(counts, 0.5), qPrintable(QString::fromStdString(points.dump())));
  } else if (name == "leave-view") {
    QVERIFY2(failedWith(run, s.objects[0].id, "no points of the object in any view: no pose written"), qPrintable(QString::fromStdString(run["failures"].dump())));
    // Seen again from one side first: that frame is not searched on a sliver, or refused, or
    // solved again; never kept as a search found it.
    QVERIFY2(failedWith(run, s.objects[0].id, "too few to search on") || failedWith(run, s.objects[0].id, "fits poorly") ||
                 failedWith(run, s.objects[0].id, "refused"),
             qPrintable(QString::fromStdString(run["failures"].dump())));
  }
  for (int k = 0; k < 2; ++k) {
    const auto f = figures(seq, k);
    report(qPrintable(name), k, f);
    QVERIFY(f.frames >= 50);
    QVERIFY2(f.maxDeg <= 5, qPrintable(QString::number(f.maxDeg)));
    QVERIFY2(f.medianDeg <= 0.5, qPrintable(QString::number(f.medianDeg)));
  }
}

void TestObjectTrackHardCases::qualitySaysWhichStartWon() {
  const auto seq = recording("fast-turn");
  const auto quality = nlohmann::json::parse(test::readText(seq / "processed/object_pose_solver/quality.json"));
  const auto run = runJson(seq);
  QCOMPARE(run["parameters"]["start_codes"].size(), std::size_t{5});
  QCOMPARE(quality["units"]["start"].get<std::string>(), std::string("grade"));
  for (const auto& [track, metrics] : quality["tracks"].items()) {
    std::set<int> codes;
    int tracked = 0;
    for (std::size_t f = 0; f < metrics["start"].size(); ++f) {
      if (metrics["rms_sdf"][f].is_null()) continue;
      ++tracked;
      // Every tracked frame says where its solve started and whether a flip was refused.
      QVERIFY2(metrics["start"][f].is_number() && metrics["flip_refused"][f].is_number(), qPrintable(QString::fromStdString(track)));
      codes.insert(metrics["start"][f].get<int>());
    }
    QCOMPARE(tracked, 60);
    // Frame 0 has only object-init's pose; later frames' predictions and previous poses win too.
    QCOMPARE(metrics["start"][0].get<int>(), 2);
    QVERIFY2(codes.size() >= 2, qPrintable(QString::fromStdString(metrics["start"].dump())));
  }
}

// Frame 30's masks damaged in every view, as a segmenter gets them wrong.
fs::path damagedCopy(test::TempDir& dir, const std::function<void(cv::Mat&)>& damage) {
  const auto root = test::copyTree(fs::path(HOCAP_TEST_DATA) / "hard_none", dir.path() / "root");
  const auto seq = test::sequenceIn(root);
  const auto s = *io::loadSequence(seq).sequence;
  for (const auto& cam : s.realsense) {
    const auto m = seq / "processed/segmentation/sam2" / cam.serial / "mask" / "mask_000030.png";
    cv::Mat mask = cv::imread(m.string(), cv::IMREAD_GRAYSCALE);
    damage(mask);
    if (!cv::imwrite(m.string(), mask)) return {};
  }
  const auto r = test::runCli({"run", qs(seq), "--stages", "object-track"});
  if (r.exitCode != 0) qWarning("%s", qPrintable(r.out + r.err));
  return r.exitCode == 0 ? seq : fs::path();
}

void TestObjectTrackHardCases::wrongMaskIsRefusedNotAnnotated() {
  {
    // The segmenter took object 1 for object 0: object 0's label on object 1's pixels, its own
    // cleared. No start brings the box near the bunny's points: a failure, and object-init's
    // pose stands in, never a box fitted to a bunny.
    test::TempDir dir("hard-swapped-mask");
    const auto seq = damagedCopy(dir, [](cv::Mat& mask) {
      const cv::Mat zero = mask == 1, one = mask == 2;
      mask.setTo(0, zero);
      mask.setTo(1, one);
    });
    QVERIFY(!seq.empty());
    const auto run = runJson(seq);
    const auto id = io::loadSequence(seq).sequence->objects[0].id;
    QVERIFY2(failedWith(run, id, "points within"), qPrintable(QString::fromStdString(run["failures"].dump())));
    const auto fig = figures(seq, 0);
    QCOMPARE(fig.frames, 60);
    QVERIFY2(fig.maxDeg <= 5, qPrintable(QString::number(fig.maxDeg)));
  }
  {
    // Object 0's mask grown by 20 px into the table and the hand: two thirds of its points are
    // not the box. The robust fit holds the pose, and the frame next to its neighbours stays.
    test::TempDir dir("hard-grown-mask");
    const auto seq = damagedCopy(dir, [](cv::Mat& mask) {
      cv::Mat grown;
      cv::dilate(mask == 1, grown, cv::getStructuringElement(cv::MORPH_RECT, {41, 41}));
      mask.setTo(1, grown & (mask == 0));
    });
    QVERIFY(!seq.empty());
    const auto fig = figures(seq, 0);
    QCOMPARE(fig.frames, 60);
    QVERIFY2(fig.maxDeg <= 0.5, qPrintable(QString::number(fig.maxDeg)));
  }
}

QTEST_GUILESS_MAIN(TestObjectTrackHardCases)
#include "test_object_track_hard_cases.moc"
