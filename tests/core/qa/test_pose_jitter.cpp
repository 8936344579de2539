// Jitter is acceleration far past a track's own motion: a fast but smooth turn is not, a pose
// jumping back and forth over a stretch is, and the stretch reported covers the jumps.
#include <QtTest>
#include <random>

#include "qa/finding.h"
#include "qa/penetration_findings.h"
#include "qa/pose_jitter.h"

using namespace hocap;

namespace {

// A lifted object turning 4 deg and moving 5 mm per frame along a curve, with 0.2 mm / 0.05 deg
// of estimation noise.
std::vector<std::optional<Eigen::Isometry3d>> smoothTrack(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> mm(0, 0.0002), rad(0, 0.05 * M_PI / 180);
  std::vector<std::optional<Eigen::Isometry3d>> out(static_cast<std::size_t>(n));
  for (int f = 0; f < n; ++f) {
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() = (Eigen::AngleAxisd(f * 4 * M_PI / 180, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(rad(rng), Eigen::Vector3d(rad(rng), rad(rng), 1).normalized()))
                     .toRotationMatrix();
    p.translation() = Eigen::Vector3d(0.2 * std::sin(f * 0.03), 0.005 * f, 0.1 + 0.05 * std::sin(f * 0.05)) + Eigen::Vector3d(mm(rng), mm(rng), mm(rng));
    out[static_cast<std::size_t>(f)] = p;
  }
  return out;
}

}  // namespace

class TestPoseJitter : public QObject {
  Q_OBJECT
 private slots:
  void smoothFastMotionIsNotJitter();
  void aJitteredStretchIsFound();
  void unsetFramesAreSkipped();
  void rankingPutsTheWorstFirst();
  void penetrationPastContactIsAStretch();
};

void TestPoseJitter::smoothFastMotionIsNotJitter() {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const auto findings = qa::poseJitter("G01_1", smoothTrack(300, seed));
    QVERIFY2(findings.empty(), findings.empty() ? "" : findings.front().detail.c_str());
  }
}

void TestPoseJitter::aJitteredStretchIsFound() {
  auto track = smoothTrack(120, 7);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jump(-0.004, 0.004);
  for (int f = 40; f < 48; ++f) track[static_cast<std::size_t>(f)]->translation() += Eigen::Vector3d(jump(rng), jump(rng), jump(rng));
  const auto findings = qa::poseJitter("G01_1", track);
  QCOMPARE(findings.size(), std::size_t{1});
  const auto& f = findings.front();
  QCOMPARE(QString::fromStdString(f.kind), QString("jitter"));
  QCOMPARE(QString::fromStdString(f.track), QString("G01_1"));
  QVERIFY2(f.frames.begin <= 41 && f.frames.end >= 47 && f.frames.begin >= 38 && f.frames.end <= 50, qPrintable(QString::fromStdString(f.frames.text())));
  QVERIFY(f.score >= 12);
}

void TestPoseJitter::unsetFramesAreSkipped() {
  auto track = smoothTrack(100, 2);
  for (int f = 30; f < 40; ++f) track[static_cast<std::size_t>(f)].reset();  // the object out of view
  QVERIFY(qa::poseJitter("G01_1", track).empty());
  QVERIFY(qa::poseJitter("G01_1", {}).empty());
}

void TestPoseJitter::rankingPutsTheWorstFirst() {
  std::vector<qa::RecordingFindings> r(3);
  r[0].path = "a";
  r[1].path = "b";
  r[1].findings = {{"jitter", "x", "", {0, 3}, 20, ""}, {"file", "recording", "", {0, 10}, 100, ""}};
  r[2].path = "c";
  r[2].findings = {{"jitter", "y", "", {5, 9}, 50, ""}};
  qa::rank(r);
  QCOMPARE(r[0].path.string(), std::string("b"));
  QCOMPARE(r[0].findings.front().kind, std::string("file"));
  QCOMPARE(r[1].path.string(), std::string("c"));
  QCOMPARE(r[2].path.string(), std::string("a"));
  const auto j = qa::toJson(r);
  QCOMPARE(j["recordings"][0]["score"].get<double>(), 100.0);
  QCOMPARE(j["recordings"][0]["findings"][1]["frames"][1].get<int>(), 3);
  QVERIFY(qa::hasFileFinding(r));
}

// Contact leaves a fraction of a mm inside; a hand through an object is centimetres, and the
// stretch covers its frames.
void TestPoseJitter::penetrationPastContactIsAStretch() {
  std::vector<std::optional<double>> depth(60, 0.0003);
  depth[10].reset();
  for (int f = 30; f < 36; ++f) depth[static_cast<std::size_t>(f)] = 0.02;
  depth[33] = 0.004;  // one shallower frame inside the stretch does not split it
  const auto found = qa::penetrationStretches("right", depth);
  QCOMPARE(found.size(), std::size_t{1});
  QCOMPARE(found.front().kind, std::string("penetration"));
  QCOMPARE(found.front().frames, (pipeline::FrameRange{30, 36}));
  QCOMPARE(found.front().score, 12 * 0.02 / 0.005);
  QVERIFY(qa::penetrationStretches("left", std::vector<std::optional<double>>(60, 0.004)).empty());
}

QTEST_APPLESS_MAIN(TestPoseJitter)
#include "test_pose_jitter.moc"
