// The findings only a dataset shows: a recording whose track is off in every frame (no outlier
// frame within it) stands out against the other recordings' typical values; a recording whose
// hands were fitted with another shape than the same subject's other recordings is named. A
// handful of recordings, or two of a subject, are not enough to call one the odd one.
#include <QtTest>

#include "qa/dataset_spread.h"
#include "qa/hand_shape.h"
#include "qa/stretches.h"

using namespace hocap;

namespace {

qa::RecordingFindings recording(const std::string& name, double depthMm, int frames = 30) {
  qa::RecordingFindings r;
  r.path = "/ds/subject_1/" + name;
  r.frames = frames;
  qa::Series s(static_cast<std::size_t>(frames));
  for (int f = 0; f < frames; ++f) s[static_cast<std::size_t>(f)] = depthMm + 0.1 * (f % 3);
  r.signs["depth_mm right"] = s;
  r.signs["depth_mm G01_1"] = qa::Series(static_cast<std::size_t>(frames), 1.0);
  return r;
}

}  // namespace

class TestDatasetFindings : public QObject {
  Q_OBJECT
 private slots:
  void aRecordingOffEverywhereStandsOut() {
    std::vector<qa::RecordingFindings> recs;
    for (int i = 0; i < 5; ++i) recs.push_back(recording("r" + std::to_string(i), 2.0 + 0.2 * i));
    recs.push_back(recording("off", 22.0));
    qa::addDatasetSpreadFindings(recs);
    for (int i = 0; i < 5; ++i) QVERIFY(recs[static_cast<std::size_t>(i)].findings.empty());
    QCOMPARE(recs[5].findings.size(), std::size_t{1});
    const auto& f = recs[5].findings.front();
    QCOMPARE(f.kind, std::string(qa::kind::kPoseVsDepth));
    QCOMPARE(f.track, std::string("right"));
    QCOMPARE(f.frames, (pipeline::FrameRange{0, 30}));
    QVERIFY(f.score >= 12);
    // Three recordings are no dataset spread.
    std::vector<qa::RecordingFindings> few{recording("a", 2), recording("b", 2.1), recording("c", 30)};
    qa::addDatasetSpreadFindings(few);
    for (const auto& r : few) QVERIFY(r.findings.empty());
  }
  void anotherHandShapeIsNamed() {
    std::vector<qa::RecordingFindings> recs(4);
    std::vector<std::optional<qa::HandShape>> shapes;
    for (int i = 0; i < 4; ++i) {
      recs[static_cast<std::size_t>(i)].frames = 10;
      qa::HandShape s{"subject_1", {0.1 * i, -0.05 * i}, "run.json", {"right", "left"}};
      if (i == 3) s.betas[0] = 2.5;  // another person's hands, or a bad calibration
      shapes.push_back(s);
    }
    qa::addHandShapeFindings(recs, shapes);
    for (int i = 0; i < 3; ++i) QVERIFY(recs[static_cast<std::size_t>(i)].findings.empty());
    QCOMPARE(recs[3].findings.size(), std::size_t{2});  // both hands share the betas
    QCOMPARE(recs[3].findings[0].kind, std::string(qa::kind::kHandShape));
    QCOMPARE(recs[3].findings[0].frames, (pipeline::FrameRange{0, 10}));
    // Two recordings of a subject: neither is the odd one.
    std::vector<qa::RecordingFindings> two(2);
    qa::addHandShapeFindings(two, {shapes[0], shapes[3]});
    QVERIFY(two[0].findings.empty() && two[1].findings.empty());
  }
};

QTEST_APPLESS_MAIN(TestDatasetFindings)
#include "test_dataset_findings.moc"
