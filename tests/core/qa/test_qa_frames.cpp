// The per-frame QA file fails exactly the frames a finding covers, in its track's column (and a
// label finding's view's), and the scan's cache gives back what was written only while the
// recording's files stay as they were.
#include <QtTest>
#include <fstream>
#include <sstream>

#include "qa/qa_frames.h"
#include "qa/scan_cache.h"
#include "test_support.h"

using namespace hocap;
namespace fs = std::filesystem;

namespace {

std::vector<std::vector<std::string>> rows(const std::string& csv) {
  std::vector<std::vector<std::string>> out;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::istringstream l(line);
    for (std::string c; std::getline(l, c, ',');) cells.push_back(c);
    out.push_back(cells);
  }
  return out;
}

qa::RecordingFindings sample(const fs::path& path) {
  qa::RecordingFindings r;
  r.path = path;
  r.frames = 10;
  r.tracks = {"G01_1", "right", "cam_a", "recording"};
  r.findings.push_back({qa::kind::kPoseVsDepth, "right", "", {2, 5}, 30, "off the depth"});
  r.findings.push_back({qa::kind::kLabel2d, "right", "cam_a", {4, 6}, 20, "label, \"shifted\""});
  r.signs["depth_mm right"] = {1.0, std::nullopt, 2.5};
  return r;
}

}  // namespace

class TestQaFrames : public QObject {
  Q_OBJECT
 private slots:
  void findingsFailTheirFramesAndTracks() {
    const auto t = rows(qa::qaFramesCsv(sample("/x")));
    QCOMPARE(t.size(), std::size_t{11});
    QCOMPARE(t[0], (std::vector<std::string>{"frame", "G01_1", "right", "cam_a", "recording"}));
    QCOMPARE(t[1 + 1][2], std::string("pass"));
    QCOMPARE(t[1 + 2][2], std::string("fail:pose_vs_depth"));
    QCOMPARE(t[1 + 4][2], std::string("fail:label_2d;pose_vs_depth"));
    QCOMPARE(t[1 + 4][3], std::string("fail:label_2d"));
    QCOMPARE(t[1 + 5][2], std::string("fail:label_2d"));
    QCOMPARE(t[1 + 6][2], std::string("pass"));
    for (std::size_t f = 1; f < t.size(); ++f) QCOMPARE(t[f][1], std::string("pass"));
  }
  void theCacheHoldsWhileNothingChanges() {
    test::TempDir dir("qa-cache");
    const fs::path rec = dir.path() / "subject_1" / "20240101_000000";
    fs::create_directories(rec / "cam_a");
    std::ofstream(rec / "meta.yaml") << "num_frames: 10\n";
    std::ofstream(rec / "cam_a" / "label_000000.npz") << "x";
    const auto fp = qa::recordingFingerprint(rec);
    qa::CachedScan scan{sample(rec), qa::HandShape{"subject_1", {0.5, -1}, "the subject's shape file", {"right"}}};
    qa::writeCachedScan(rec, fp, scan);
    QCOMPARE(qa::recordingFingerprint(rec), fp);  // its own folder is not part of it
    const auto back = qa::readCachedScan(rec, fp);
    QVERIFY(back);
    QCOMPARE(qa::toJson(back->recording, true), qa::toJson(scan.recording, true));
    QVERIFY(back->shape && back->shape->betas[1] == -1);
    // A file that grows, a new file, a changed calibration: another fingerprint.
    std::ofstream(rec / "cam_a" / "label_000000.npz", std::ios::app) << "y";
    const auto fp2 = qa::recordingFingerprint(rec);
    QVERIFY(fp2 != fp);
    QVERIFY(!qa::readCachedScan(rec, fp2));
    fs::create_directories(dir.path() / "calibration");
    std::ofstream(dir.path() / "calibration" / "e.yaml") << "z";
    QVERIFY(qa::recordingFingerprint(rec) != fp2);
    // A damaged cache is no cache.
    std::ofstream(rec / qa::kQaFolder / qa::kFindingsFile) << "{";
    QVERIFY(!qa::readCachedScan(rec, fp));
  }
  void csvQuotesWhatNeedsIt() {
    const auto csv = qa::toCsv({sample("/a,b")});
    QVERIFY2(csv.find("\"/a,b\",30,pose_vs_depth,right,,2,5,30,off the depth") != std::string::npos, csv.c_str());
    QVERIFY2(csv.find("\"label, \"\"shifted\"\"\"") != std::string::npos, csv.c_str());
  }
};

QTEST_APPLESS_MAIN(TestQaFrames)
#include "test_qa_frames.moc"
