// `hocap run --stages segment` without SAM2 masks: the built-in segmenter from the simulated
// two clicks per object, carried into every view and propagated through the frames, against
// the ground-truth masks; the stages after it read its masks (processed/segmentation/studio).
// The short fixture moves its objects ten times faster than a recording (a whole carry in a few
// frames), so IoU is judged over the frames before the first lift; the 300-frame figure comes
// from tests/acceptance/evaluate_segmentation.py.
#include <QtTest>

#include "test_support.h"

namespace fs = std::filesystem;
using namespace hocap;
using test::qs;

class TestRunSegment : public QObject {
  Q_OBJECT
 private slots:
  void builtInMasksMatchTheTruth();
  void missingPromptsNameTheFile();
};

void TestRunSegment::builtInMasksMatchTheTruth() {
  test::TempDir dir("run-segment");
  const fs::path root = test::copyTree(fs::path(HOCAP_TEST_DATA) / "synth_a", dir.path() / "root");
  const fs::path seq = test::sequenceIn(root);
  fs::remove_all(seq / "processed/segmentation/sam2");
  auto r = test::runCli({"run", qs(seq), "--stages", "segment", "--threads", "2"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
  for (const char* serial : {"037522251142", "043422252387"}) QVERIFY(fs::exists(seq / "processed/segmentation/studio" / serial / "mask/mask_000029.png"));
  const auto e = test::runPython(QString::fromStdString(test::readText(fs::path(HOCAP_SOURCE_DIR) / "tests/acceptance/evaluate_segmentation.py")), {qs(seq), "--frames", "0:6", "--bar", "0.85"});
  qInfo("%s", qPrintable(e.out.trimmed()));
  QVERIFY2(e.exitCode == 0, qPrintable(e.out + e.err));
  // The object stages take the built-in masks when there are no SAM2 ones.
  r = test::runCli({"run", qs(seq), "--stages", "object-init,object-track", "--threads", "2"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
  const std::string run = test::readText(seq / "processed/object_pose_solver/run.json");
  QVERIFY2(run.find("segmentation/studio") != std::string::npos, run.c_str());
}

void TestRunSegment::missingPromptsNameTheFile() {
  test::TempDir dir("run-segment-noprompts");
  const fs::path root = test::copyTree(fs::path(HOCAP_TEST_DATA) / "synth_a", dir.path() / "root");
  const fs::path seq = test::sequenceIn(root);
  fs::remove_all(seq / "processed/segmentation/sam2");
  fs::remove(seq / "processed/studio/prompts.json");
  const auto r = test::runCli({"run", qs(seq), "--stages", "segment"});
  QCOMPARE(r.exitCode, 1);
  QVERIFY2((r.out + r.err).contains("prompts.json"), qPrintable(r.out + r.err));
}

QTEST_GUILESS_MAIN(TestRunSegment)
#include "test_run_segment.moc"
