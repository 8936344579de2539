// The timeline's quality tracks: quality.json files as the stages write them, damaged ones
// reported without stopping the others, backups left out, badness pointing the right way for
// errors and ratios, and "next worst" walking from one bad stretch to the next.
#include <QtTest>
#include <cstdlib>
#include <fstream>

#include "io/sequence.h"
#include "review/quality_tracks.h"
#include "test_support.h"

using namespace hocap;
namespace fs = std::filesystem;

class TestQualityTracks : public QObject {
  Q_OBJECT
 private slots:
  void parsesARealShapedFile();
  void nullsAreNoValue();
  void malformedFileIsAProblemOthersStillLoad();
  void wrongLengthsArePaddedOrCut();
  void hostileNumFramesBoundedByTheFile();
  void backupIsIgnored();
  void tracksFollowPipelineOrder();
  void badnessDirectionMmVersusRatio();
  void flatTrackIsNotAllRed();
  void refusedFlipsAndUnusualStartsShowAsBad();
  void nextWorstWalksThroughBadStretches();
  void nextWorstIsMinusOneWithoutValues();
  void readsTheDemoRecording();
};

namespace {

void writeFile(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

// Shaped like processed/object_pose_solver/quality.json of the demo recording.
const char* kObjectTrack = R"({"num_frames": 4, "stage": "object-track",
 "tracks": {"S01_1": {"inlier_fraction": [1.0, 0.99, null, 0.5],
                      "rms_sdf": [1.40, 1.52, 1.48, 9.7]}},
 "units": {"inlier_fraction": "ratio", "rms_sdf": "mm"}})";

const review::QualityTrack* find(const review::QualityTracks& q, const std::string& stage, const std::string& subject,
                                 const std::string& metric) {
  for (const auto& t : q.tracks)
    if (t.stage == stage && t.subject == subject && t.metric == metric) return &t;
  return nullptr;
}

bool hasProblemAbout(const review::QualityTracks& q, const fs::path& file, const QString& words) {
  for (const auto& p : q.problems)
    if (p.file == file.string() && QString::fromStdString(p.message).contains(words, Qt::CaseInsensitive)) return true;
  return false;
}

review::QualityTrack makeTrack(std::string metric, std::string unit, const std::vector<std::optional<float>>& values) {
  review::QualityTrack t;
  t.stage = "object-track";
  t.subject = "G01_1";
  t.metric = std::move(metric);
  t.unit = std::move(unit);
  t.values = values;
  review::fitBadnessAnchors(t);
  return t;
}

}  // namespace

void TestQualityTracks::parsesARealShapedFile() {
  const auto q = review::parseQualityJson(kObjectTrack, "/seq/processed/object_pose_solver/quality.json", 4);
  QVERIFY2(q.problems.empty(), q.problems.empty() ? "" : q.problems.front().message.c_str());
  QCOMPARE(q.num_frames, 4);
  QCOMPARE(q.tracks.size(), std::size_t(2));
  const auto* rms = find(q, "object-track", "S01_1", "rms_sdf");
  QVERIFY(rms);
  QCOMPARE(rms->unit, std::string("mm"));
  QCOMPARE(rms->values.size(), std::size_t(4));
  QVERIFY(rms->values[1].has_value());
  QCOMPARE(*rms->values[1], 1.52f);
  QVERIFY(!rms->higherIsBetter);
  const auto* inliers = find(q, "object-track", "S01_1", "inlier_fraction");
  QVERIFY(inliers);
  QCOMPARE(inliers->unit, std::string("ratio"));
  QVERIFY(inliers->higherIsBetter);
  // The 9.7 mm and the 0.5 inlier fraction are the worst of their tracks.
  QCOMPARE(*rms->badness(3), 1.f);
  QCOMPARE(*inliers->badness(3), 1.f);
  QCOMPARE(review::nextWorstFrame(q, -1), 3);
}

void TestQualityTracks::nullsAreNoValue() {
  const auto q = review::parseQualityJson(kObjectTrack, "q.json", 4);
  const auto* inliers = find(q, "object-track", "S01_1", "inlier_fraction");
  QVERIFY(inliers);
  QVERIFY(!inliers->values[2].has_value());
  QVERIFY(!inliers->badness(2).has_value());
  QVERIFY(inliers->badness(1).has_value());
  QVERIFY(!inliers->badness(-1).has_value());
  QVERIFY(!inliers->badness(4).has_value());
}

void TestQualityTracks::malformedFileIsAProblemOthersStillLoad() {
  test::TempDir dir("quality_malformed");
  const fs::path processed = dir.path() / "processed";
  writeFile(processed / "object_pose_solver" / "quality.json", kObjectTrack);
  const fs::path broken = processed / "hand_pose_solver" / "quality.json";
  writeFile(broken, R"({"stage": "hand-fit", "num_frames": 4, "tracks": {"right": {"joint_error": [1, 2,)");
  const fs::path wrongShape = processed / "segmentation" / "quality.json";
  writeFile(wrongShape, R"({"stage": "segment", "num_frames": 4, "tracks": [1, 2, 3]})");
  const fs::path badMetric = processed / "hand_detection" / "quality.json";
  writeFile(badMetric, R"({"stage": "hand-detect", "num_frames": 4,
    "tracks": {"right": {"views": 7, "joints": [21, "x", 21, 21]}, "left": 3}, "units": {"views": "count"}})");

  const auto q = review::readQualityTracks(dir.path(), 4);
  QVERIFY(find(q, "object-track", "S01_1", "rms_sdf"));
  QVERIFY(find(q, "object-track", "S01_1", "inlier_fraction"));
  QVERIFY(hasProblemAbout(q, broken, "JSON"));
  QVERIFY(hasProblemAbout(q, wrongShape, "tracks"));
  QVERIFY(hasProblemAbout(q, badMetric, "'right' / 'views'"));
  QVERIFY(hasProblemAbout(q, badMetric, "'left'"));
  QVERIFY(hasProblemAbout(q, badMetric, "neither a number nor null"));
  // The valid metric of the partly damaged file still loads; its bad entry is no value.
  const auto* joints = find(q, "hand-detect", "right", "joints");
  QVERIFY(joints);
  QVERIFY(!joints->values[1].has_value());
  QVERIFY(joints->values[2].has_value());
  QVERIFY(!find(q, "hand-fit", "right", "joint_error"));
  QVERIFY(!find(q, "hand-detect", "right", "views"));
  QCOMPARE(q.problems.size(), std::size_t(5));
}

void TestQualityTracks::wrongLengthsArePaddedOrCut() {
  const fs::path file = "/seq/processed/x/quality.json";
  const auto q = review::parseQualityJson(R"({"stage": "joint", "num_frames": 6,
    "tracks": {"G01_1": {"rms_sdf": [1, 2, 3, 4, 5, 6], "surface_rms": [1, 2]}}, "units": {}})", file, 4);
  QVERIFY(hasProblemAbout(q, file, "num_frames is 6"));
  QVERIFY(hasProblemAbout(q, file, "'G01_1' / 'rms_sdf' has 6 values for 4 frames"));
  QVERIFY(hasProblemAbout(q, file, "'G01_1' / 'surface_rms' has 2 values for 4 frames"));
  const auto* cut = find(q, "joint", "G01_1", "rms_sdf");
  const auto* padded = find(q, "joint", "G01_1", "surface_rms");
  QVERIFY(cut && padded);
  QCOMPARE(cut->values.size(), std::size_t(4));
  QCOMPARE(*cut->values[3], 4.f);
  QCOMPARE(padded->values.size(), std::size_t(4));
  QVERIFY(padded->values[1].has_value());
  QVERIFY(!padded->values[2].has_value());
  QVERIFY(!padded->values[3].has_value());
}

// With the recording's length unknown (0), num_frames sized every track: 2^31 - 1 allocated
// 16 GiB per metric, 2^32 + 1 was read as 1. Now the file's own longest series bounds it.
void TestQualityTracks::hostileNumFramesBoundedByTheFile() {
  const fs::path file = "/seq/processed/x/quality.json";
  for (const char* n : {"2147483647", "4294967297"}) {
    const auto q = review::parseQualityJson(std::string(R"({"stage": "joint", "num_frames": )") + n +
                                                R"(, "tracks": {"G01_1": {"rms_sdf": [1, 2, 3]}}, "units": {}})",
                                            file, 0);
    QCOMPARE(q.num_frames, 3);
    QVERIFY(hasProblemAbout(q, file, QString("num_frames is ") + n));
    const auto* t = find(q, "joint", "G01_1", "rms_sdf");
    QVERIFY(t);
    QCOMPARE(t->values.size(), std::size_t(3));
  }
  const auto deep = review::parseQualityJson(R"({"tracks": )" + std::string(100000, '[') + std::string(100000, ']') + "}", file, 4);
  QVERIFY(hasProblemAbout(deep, file, "nests deeper"));
  QVERIFY(deep.tracks.empty());
}

void TestQualityTracks::backupIsIgnored() {
  test::TempDir dir("quality_backup");
  const fs::path processed = dir.path() / "processed";
  writeFile(processed / "object_pose_solver" / "quality.json", kObjectTrack);
  writeFile(processed / "backup" / "object-track" / "20261213T133705.912Z" / "object_pose_solver" / "quality.json",
            R"({"stage": "object-track", "num_frames": 4, "tracks": {"OLD_1": {"rms_sdf": [1, 2, 3, 4]}}, "units": {}})");
  writeFile(processed / "backup" / "segment" / "x" / "segmentation" / "quality.json", "{broken");
  const auto q = review::readQualityTracks(dir.path(), 4);
  QVERIFY(q.problems.empty());
  QCOMPARE(q.tracks.size(), std::size_t(2));
  for (const auto& t : q.tracks) QCOMPARE(t.subject, std::string("S01_1"));
}

void TestQualityTracks::tracksFollowPipelineOrder() {
  test::TempDir dir("quality_order");
  const fs::path processed = dir.path() / "processed";
  // Folder names sort differently from the pipeline order on purpose.
  writeFile(processed / "a_hand_pose_solver" / "quality.json", R"({"stage": "hand-fit", "num_frames": 2,
    "tracks": {"left": {"surface_rms": [1, 2]}, "right": {"surface_rms": [1, 2], "joint_error": [1, 2]}}, "units": {}})");
  writeFile(processed / "b_object_pose_solver" / "quality.json", R"({"stage": "object-track", "num_frames": 2,
    "tracks": {"right": {"rms_sdf": [1, 2]}, "G02_1": {"rms_sdf": [1, 2]}, "G01_1": {"rms_sdf": [1, 2]}}, "units": {}})");
  writeFile(processed / "c_segmentation" / "quality.json", R"({"stage": "segment", "num_frames": 2,
    "tracks": {"G01_1": {"pixels": [1, 2]}}, "units": {"pixels": "px"}})");
  const auto q = review::readQualityTracks(dir.path(), 2);
  QVERIFY(q.problems.empty());
  QStringList order;
  for (const auto& t : q.tracks) order << QString::fromStdString(t.stage + " " + t.subject + " " + t.metric);
  const QStringList expected{"segment G01_1 pixels",       "object-track G01_1 rms_sdf",  "object-track G02_1 rms_sdf",
                             "object-track right rms_sdf", "hand-fit right joint_error", "hand-fit right surface_rms",
                             "hand-fit left surface_rms"};
  QCOMPARE(order, expected);
}

void TestQualityTracks::badnessDirectionMmVersusRatio() {
  // Errors in mm: the large ones are bad. IoU as a ratio: the small ones are bad.
  std::vector<std::optional<float>> mm, iou;
  for (int f = 0; f < 40; ++f) {
    mm.push_back(2.f + 0.01f * static_cast<float>(f % 5));
    iou.push_back(0.9f + 0.001f * static_cast<float>(f % 5));
  }
  mm[20] = 30.f;
  iou[20] = 0.2f;
  const auto err = makeTrack("sdf_mm", "mm", mm);
  const auto ratio = makeTrack("iou_after", "ratio", iou);
  QVERIFY(!err.higherIsBetter);
  QVERIFY(ratio.higherIsBetter);
  QVERIFY(err.bad > err.good);
  QVERIFY(ratio.bad < ratio.good);
  QCOMPARE(*err.badness(20), 1.f);
  QCOMPARE(*ratio.badness(20), 1.f);
  QVERIFY(*err.badness(0) < 0.05f);
  QVERIFY(*ratio.badness(0) < 0.05f);
  // Linear between the anchors.
  auto mid = makeTrack("sdf_mm", "mm", mm);
  mid.values[3] = (mid.good + mid.bad) / 2;
  QVERIFY(std::abs(*mid.badness(3) - 0.5f) < 1e-3f);
  // Better than good is 0, not negative.
  mid.values[3] = mid.good - 100;
  QCOMPARE(*mid.badness(3), 0.f);
  // The real metric names: counts of evidence are better high, counts of swaps better low.
  QVERIFY(review::isHigherBetter("views", "count"));
  QVERIFY(review::isHigherBetter("inlier_fraction", "ratio"));
  QVERIFY(review::isHigherBetter("visible_views", "count"));
  QVERIFY(review::isHigherBetter("mask_px", "px"));
  QVERIFY(!review::isHigherBetter("swapped_views", "count"));
  QVERIFY(!review::isHigherBetter("reprojection", "px"));
  QVERIFY(!review::isHigherBetter("edge_px", "px"));
  QVERIFY(!review::isHigherBetter("rotation_change", "deg"));
  QVERIFY(!review::isHigherBetter("penetration_after", "mm"));
}

void TestQualityTracks::flatTrackIsNotAllRed() {
  // Always 21 joints: no spread; the tiny wiggle stays good, a real drop is bad.
  std::vector<std::optional<float>> joints(50, 21.f);
  joints[7] = 21.001f;
  joints[9] = 10.f;
  const auto t = makeTrack("joints", "count", joints);
  QCOMPARE(*t.badness(0), 0.f);
  QCOMPARE(*t.badness(7), 0.f);
  QCOMPARE(*t.badness(9), 1.f);
}

void TestQualityTracks::refusedFlipsAndUnusualStartsShowAsBad() {
  // object-track's per-frame start codes (0 predicted, 1 previous, 2 object-init, 3 neighbours,
  // 4 search) and its flip flag: a reviewer scanning the timeline sees the refused flip and the
  // frames that needed their neighbours or a search, not the usual starts.
  std::vector<std::optional<float>> flips(40, 0.f), starts(40, 0.f);
  flips[12] = 1.f;
  for (int f = 0; f < 40; f += 3) starts[static_cast<std::size_t>(f)] = 1.f;
  starts[12] = 3.f;
  starts[30] = 4.f;
  const auto flip = makeTrack("flip_refused", "flag", flips), start = makeTrack("start", "grade", starts);
  QVERIFY(!flip.higherIsBetter && !start.higherIsBetter);
  QCOMPARE(*flip.badness(11), 0.f);
  QCOMPARE(*flip.badness(12), 1.f);
  // A grade's scale is fixed (0 to 4), not the track's spread: the previous frame's start is a
  // quarter, the neighbours three quarters, a search fully bad.
  QCOMPARE(*start.badness(1), 0.f);
  QCOMPARE(*start.badness(3), 0.25f);
  QCOMPARE(*start.badness(12), 0.75f);
  QCOMPARE(*start.badness(30), 1.f);
  // A flag set on most frames is still bad where set.
  const auto mostly = makeTrack("flip_refused", "flag", std::vector<std::optional<float>>(10, 1.f));
  QCOMPARE(*mostly.badness(4), 1.f);
}

void TestQualityTracks::nextWorstWalksThroughBadStretches() {
  review::QualityTracks q;
  q.num_frames = 100;
  std::vector<std::optional<float>> values(100, 1.f);
  for (int f = 30; f <= 37; ++f) values[static_cast<std::size_t>(f)] = 10.f;  // the worst stretch
  values[33] = 12.f;                                                            // its peak
  values[70] = 6.f;                                                             // a milder one
  values[71] = 7.f;
  values[72] = 6.f;
  values[5] = 3.f;   // a single slightly bad frame
  values[90] = std::nullopt;
  q.tracks.push_back(makeTrack("rms_sdf", "mm", values));
  // A second track, flat: the worst over all tracks is the first one's.
  q.tracks.push_back(makeTrack("inlier_fraction", "ratio", std::vector<std::optional<float>>(100, 1.f)));

  QCOMPARE(review::nextWorstFrame(q, -1), 33);
  QCOMPARE(review::nextWorstFrame(q, 33), 71);
  QCOMPARE(review::nextWorstFrame(q, 71), 5);
  QCOMPARE(review::nextWorstFrame(q, 5), 33);  // past the last bad stretch: back to the worst
  // From anywhere, never within minGap of where the reviewer is.
  const int fromInside = review::nextWorstFrame(q, 31);
  QVERIFY2(std::abs(fromInside - 31) > 5, qPrintable(QString::number(fromInside)));
  QCOMPARE(review::nextWorstFrame(q, 33, 0), 30);  // minGap 0: the next in the ranking
  // A frame without any value is never ranked; starting from one gives the worst.
  q.tracks.resize(1);
  QCOMPARE(review::nextWorstFrame(q, 90), 33);
}

void TestQualityTracks::nextWorstIsMinusOneWithoutValues() {
  review::QualityTracks q;
  q.num_frames = 20;
  QCOMPARE(review::nextWorstFrame(q, -1), -1);
  q.tracks.push_back(makeTrack("rms_sdf", "mm", std::vector<std::optional<float>>(20)));
  QCOMPARE(review::nextWorstFrame(q, -1), -1);
  QCOMPARE(review::nextWorstFrame(q, 3), -1);
}

// A whole pipeline run's quality files (the annotated fixture, made by `hocap run` in this
// suite's run): every stage's tracks read, in pipeline order, one value per frame.
void TestQualityTracks::readsTheDemoRecording() {
  const fs::path seq = test::sequenceIn(fs::path(HOCAP_TEST_DATA) / "annotated_a");
  QVERIFY2(fs::exists(seq / "processed"), seq.string().c_str());
  const int N = io::loadSequence(seq).sequence->numFrames();
  const auto q = review::readQualityTracks(seq, N);
  QVERIFY2(q.problems.empty(), q.problems.empty() ? "" : (q.problems.front().file + ": " + q.problems.front().message).c_str());
  QVERIFY(q.tracks.size() > 20);
  QCOMPARE(q.tracks.front().stage, std::string("segment"));
  for (const auto& t : q.tracks) QCOMPARE(t.values.size(), std::size_t(N));
  QVERIFY(review::nextWorstFrame(q, -1) >= 0);
}

QTEST_MAIN(TestQualityTracks)
#include "test_quality_tracks.moc"
