// The Sequence loader on trees the toolkit's layout defines (v2 and v1): calibration equal to
// numpy's, and bad input reported per file and frame while the valid rest stays usable.
#include <QtTest>
#include <nlohmann/json.hpp>

#include "io/sequence.h"
#include "io/sequence_check.h"
#include "test_support.h"

using namespace hocap;

class TestSequence : public QObject {
  Q_OBJECT
 private slots:
  void loadsV2LikeNumpy();
  void loadsV1LikeNumpy();
  void missingIntrinsicsSkipsOnlyThatCamera();
  void missingExtrinsicsFile();
  void nonRigidExtrinsicsEntry();
  void nonNumericYaml();
  void frameMissingInOneView();
  void corruptImages();
  void annotationSurveyFindsBadArrays();
  void missingMeta();
};

static bool mentions(const io::Problems& problems, const std::string& file, const std::string& word, int frame = -2) {
  for (const auto& p : problems)
    if (p.file.find(file) != std::string::npos && p.message.find(word) != std::string::npos && (frame == -2 || p.frame == frame))
      return true;
  return false;
}

static QString dump(const io::Problems& problems) {
  QString s;
  for (const auto& p : problems) s += QString::fromStdString(p.file + ": " + p.message + "\n");
  return s;
}

static void compareWithExpected(const std::filesystem::path& root) {
  const auto expected = nlohmann::json::parse(test::readText(root / "expected.json"));
  const auto load = io::loadSequence(test::sequenceIn(root));
  QVERIFY2(load.problems.empty(), qPrintable(dump(load.problems)));
  QVERIFY(load.sequence);
  const auto& seq = *load.sequence;
  QCOMPARE(seq.numFrames(), expected["num_frames"].get<int>());
  QCOMPARE(seq.realsense.size(), std::size_t{8});
  for (const auto& cam : seq.realsense) {
    const auto& e = expected["cameras"][cam.serial];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) QCOMPARE(cam.K(r, c), e["K"][r][c].get<double>());
    QVERIFY(cam.world_from_cam);
    for (int i = 0; i < 3; ++i) QVERIFY(std::abs(cam.world_from_cam->translation()[i] - e["center"][i].get<double>()) < 1e-9);
  }
  QCOMPARE(seq.objects.size(), std::size_t{2});
  QCOMPARE(QString::fromStdString(seq.objects[1].name), QStringLiteral("mustard_bottle"));
  QCOMPARE(seq.betas.size(), std::size_t{10});
  QCOMPARE(seq.betas[0], -0.5);
  QVERIFY(checkFrames(seq).empty());
}

void TestSequence::loadsV2LikeNumpy() {
  compareWithExpected(test::sharedTree("v2"));
  const auto seq = *io::loadSequence(test::sequenceIn(test::sharedTree("v2"))).sequence;
  QVERIFY(seq.layout == io::Layout::V2);
  QVERIFY(seq.hololens);
  QCOMPARE(seq.hololens->width, 1280);
  QCOMPARE(seq.meta.mano_sides, (std::vector<std::string>{"right", "left"}));
  QCOMPARE(seq.meta.rs_serials[1], std::string("043422252387"));
}

void TestSequence::loadsV1LikeNumpy() {
  compareWithExpected(test::sharedTree("v1"));
  QVERIFY(io::loadSequence(test::sequenceIn(test::sharedTree("v1"))).sequence->layout == io::Layout::V1);
}

void TestSequence::missingIntrinsicsSkipsOnlyThatCamera() {
  test::TempDir dir("seq-intr");
  const auto root = test::copyTree(test::sharedTree(), dir.path() / "root");
  std::filesystem::remove(root / "calibration" / "intrinsics" / "037522251142.yaml");
  const auto load = io::loadSequence(test::sequenceIn(root));
  QVERIFY(mentions(load.problems, "037522251142.yaml", "missing"));
  QCOMPARE(load.sequence->realsense.size(), std::size_t{7});
  QVERIFY(!load.sequence->camera("037522251142"));
}

void TestSequence::missingExtrinsicsFile() {
  test::TempDir dir("seq-extr");
  const auto root = test::copyTree(test::sharedTree(), dir.path() / "root");
  std::filesystem::remove(root / "calibration" / "extrinsics" / "extrinsics_20231014.yaml");
  const auto load = io::loadSequence(test::sequenceIn(root));
  QVERIFY2(mentions(load.problems, "extrinsics_20231014.yaml", "missing"), qPrintable(dump(load.problems)));
  QCOMPARE(load.sequence->realsense.size(), std::size_t{8});  // intrinsics still usable
  QVERIFY(!load.sequence->realsense[0].world_from_cam);
}

void TestSequence::nonRigidExtrinsicsEntry() {
  test::TempDir dir("seq-rigid");
  const auto root = test::copyTree(test::sharedTree(), dir.path() / "root");
  const auto path = root / "calibration" / "extrinsics" / "extrinsics_20231014.yaml";
  auto text = test::readText(path);
  const auto line = text.find("'105322251225': [");
  QVERIFY(line != std::string::npos);
  const auto start = line + std::string("'105322251225': [").size();
  text.replace(start, text.find(',', start) - start, "3.0");  // R(0,0) = 3: not orthonormal
  test::writeText(path, text);
  const auto load = io::loadSequence(test::sequenceIn(root));
  QVERIFY2(mentions(load.problems, "extrinsics_20231014.yaml", "105322251225 is not a rigid transform"), qPrintable(dump(load.problems)));
  QVERIFY(mentions(load.problems, "extrinsics_20231014.yaml", "no extrinsics for camera 105322251225"));
  QVERIFY(load.sequence->realsense[0].world_from_cam);  // the other cameras keep their poses
}

void TestSequence::nonNumericYaml() {
  test::TempDir dir("seq-yaml");
  const auto root = test::copyTree(test::sharedTree(), dir.path() / "root");
  const auto path = root / "calibration" / "intrinsics" / "108222250342.yaml";
  auto text = test::readText(path);
  text.replace(text.find("ppx: "), 5, "ppx: 3x1.5 #");
  test::writeText(path, text);
  const auto load = io::loadSequence(test::sequenceIn(root));
  QVERIFY2(mentions(load.problems, "108222250342.yaml", "color.ppx: expected a number, got '3x1.5'"), qPrintable(dump(load.problems)));
  QCOMPARE(load.sequence->realsense.size(), std::size_t{7});
}

void TestSequence::frameMissingInOneView() {
  test::TempDir dir("seq-frame");
  const auto root = test::copyTree(test::sharedTree(), dir.path() / "root");
  const auto seqDir = test::sequenceIn(root);
  std::filesystem::remove(seqDir / "117222250549" / "color_000001.jpg");
  std::filesystem::remove(seqDir / "117222250549" / "depth_000002.png");
  const auto load = io::loadSequence(seqDir);
  QVERIFY(load.problems.empty());
  const auto problems = io::checkFrames(*load.sequence);
  QCOMPARE(problems.size(), std::size_t{2});
  QVERIFY(mentions(problems, "117222250549/color_000001.jpg", "missing", 1));
  QVERIFY(mentions(problems, "117222250549/depth_000002.png", "missing", 2));
}

void TestSequence::corruptImages() {
  test::TempDir dir("seq-img");
  const auto root = test::copyTree(test::sharedTree(), dir.path() / "root");
  const auto seqDir = test::sequenceIn(root);
  const auto jpg = seqDir / "046122250168" / "color_000002.jpg";
  std::filesystem::resize_file(jpg, std::filesystem::file_size(jpg) / 2);
  const auto png = seqDir / "105322251564" / "depth_000000.png";
  test::writeText(png, "\x89PNG garbage");
  const auto problems = io::checkFrames(*io::loadSequence(seqDir).sequence);
  QVERIFY2(mentions(problems, "046122250168/color_000002.jpg", "JPEG is truncated", 2), qPrintable(dump(problems)));
  QVERIFY2(mentions(problems, "105322251564/depth_000000.png", "PNG is corrupt", 0), qPrintable(dump(problems)));
  QCOMPARE(problems.size(), std::size_t{2});
}

void TestSequence::annotationSurveyFindsBadArrays() {
  test::TempDir dir("seq-npy");
  const auto root = test::copyTree(test::sharedTree(), dir.path() / "root");
  const auto seqDir = test::sequenceIn(root);
  const auto r = test::runPython(R"(
import sys, numpy as np
np.save(sys.argv[1] + '/poses_m.npy', np.zeros((2, 3, 51), np.float64))
np.save(sys.argv[1] + '/poses_pv.npy', np.zeros((5, 7), np.float32))
)", {QString::fromStdString(seqDir.string())});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  std::filesystem::resize_file(seqDir / "poses_o.npy", 140);
  const auto survey = io::surveyAnnotations(*io::loadSequence(seqDir).sequence);
  QVERIFY2(mentions(survey.problems, "poses_m.npy", "float64"), qPrintable(dump(survey.problems)));
  QVERIFY(mentions(survey.problems, "poses_pv.npy", "shape is (5, 7), expected (3, 7)"));
  QVERIFY(mentions(survey.problems, "poses_o.npy", "truncated"));
  QCOMPARE(survey.labelCounts.size(), std::size_t{8});
  QCOMPARE(survey.labelCounts.at("043422252387"), 3);
}

void TestSequence::missingMeta() {
  test::TempDir dir("seq-meta");
  const auto load = io::loadSequence(dir.path());
  QVERIFY(!load.sequence);
  QVERIFY(mentions(load.problems, "meta.yaml", "missing"));
  QVERIFY(!io::loadSequence(dir.path() / "nope").sequence);
}

QTEST_GUILESS_MAIN(TestSequence)
#include "test_sequence.moc"
