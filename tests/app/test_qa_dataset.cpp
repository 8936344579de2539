// Issue 28's acceptance: `hocap qa` over a released dataset (root poses, label files, images;
// no processed/ results) of eight synthetic recordings whose annotation is their ground truth:
// two clean ones (seeds 21 and 30) and six copies of the first, each with one planted fault (an
// object's poses jittered over a stretch; one view's label 2D joints shifted over a stretch; the
// right hand's poses offset from the depth; left and right swapped over a stretch; one camera's
// extrinsics turned by 2 degrees, in a second dataset; a truncated label file). Each fault must
// be among its recording's top findings with the right kind, track and frames, every faulty
// recording must rank above both clean ones, and the report's qa_frames.csv must fail the
// planted stretch.
#include <QtTest>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "io/annotation_files.h"
#include "io/layout_paths.h"
#include "io/npy.h"
#include "io/pose_tracks.h"
#include "io/sequence.h"
#include "test_support.h"

using namespace hocap;
namespace fs = std::filesystem;

class TestQaDataset : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void everyPlantedFaultIsFoundAndRanked();
  void theReportShowsThePlantedStretches();
  void aSecondScanReusesTheFirst();

 private:
  test::TempDir dir_{"qa-release"};
  fs::path root_, root2_, cleanA_, cleanB_;
  std::string turned_, shiftedView_, firstView_;
  nlohmann::json qa_;
  QString scanErr_;
};

namespace {

const nlohmann::json* recordingEnding(const nlohmann::json& qa, const std::string& tail) {
  for (const auto& r : qa["recordings"])
    if (r["path"].get<std::string>().ends_with(tail)) return &r;
  return nullptr;
}

const nlohmann::json* recordingAt(const nlohmann::json& qa, const fs::path& path) {
  for (const auto& r : qa["recordings"])
    if (fs::path(r["path"].get<std::string>()) == path) return &r;
  return nullptr;
}

// Whether one of the recording's first `top` findings has this kind and track and overlaps the
// frames [a, b).
bool foundAmongTop(const nlohmann::json& rec, const std::string& kind, const std::string& track, int a, int b, std::size_t top = 5) {
  const auto& fs = rec["findings"];
  for (std::size_t i = 0; i < fs.size() && i < top; ++i) {
    const auto& f = fs[i];
    if (f["kind"] == kind && f["track"] == track && f["frames"][0].get<int>() < b && f["frames"][1].get<int>() > a) return true;
  }
  return false;
}

std::vector<float> readFloats(const fs::path& path) { return io::readNpy(path).values<float>(); }

}  // namespace

void TestQaDataset::initTestCase() {
  root_ = dir_.path() / "ds";
  test::copyTree(fs::path(HOCAP_TEST_DATA) / "qa_rel_21", root_);
  cleanA_ = test::sequenceIn(root_);
  // The second clean recording, another subject session beside the first.
  const fs::path otherRoot = fs::path(HOCAP_TEST_DATA) / "qa_rel_30";
  const fs::path otherSeq = test::sequenceIn(otherRoot);
  cleanB_ = cleanA_.parent_path() / (otherSeq.filename().string() + "_b");
  fs::copy(otherSeq, cleanB_, fs::copy_options::recursive);
  const auto copyA = [&](const std::string& tail) {
    const fs::path to = cleanA_.string() + tail;
    fs::copy(cleanA_, to, fs::copy_options::recursive);
    return to;
  };
  const auto load = io::loadSequence(cleanA_);
  QVERIFY(load.sequence);
  const auto& seq = *load.sequence;
  const int K = static_cast<int>(seq.objects.size()), N = seq.numFrames();
  QCOMPARE(N, 60);

  // Object 0 jitters over 20..27.
  {
    const fs::path rec = copyA("_jitter");
    QVERIFY(test::jitterObjectPoses(rec / io::paths::kPosesO, K, N, 20, 28, 0.004));
  }
  // One view's label 2D joints shifted by 12 px over 30..40.
  {
    const fs::path rec = copyA("_label");
    shiftedView_ = seq.realsense[2].serial;
    for (int f = 30; f < 40; ++f) {
      const fs::path file = rec / shiftedView_ / ("label_" + io::frameId(f) + ".npz");
      auto l = io::readLabelFrame(file);
      for (auto& side : l.hand_joints_2d)
        for (auto& j : side)
          if (j.x() >= 0) j.x() += 12;
      io::writeLabelFrame(file, l);
    }
  }
  // The right hand 25 mm off the depth over 10..22 (a step: not jitter, not a swap).
  {
    const fs::path rec = copyA("_offset");
    auto m = readFloats(rec / io::paths::kPosesM);
    for (int f = 10; f < 22; ++f) m[static_cast<std::size_t>(f) * 51 + 48 + 2] += 0.025f;
    io::writePosesM(rec / io::paths::kPosesM, io::NpyArray::from({2, static_cast<std::size_t>(N), 51}, std::span<const float>(m)));
  }
  // Left and right exchanged over 40..50.
  {
    const fs::path rec = copyA("_swap");
    auto m = readFloats(rec / io::paths::kPosesM);
    for (int f = 40; f < 50; ++f)
      for (int i = 0; i < 51; ++i)
        std::swap(m[static_cast<std::size_t>(f) * 51 + static_cast<std::size_t>(i)], m[(static_cast<std::size_t>(N) + static_cast<std::size_t>(f)) * 51 + static_cast<std::size_t>(i)]);
    io::writePosesM(rec / io::paths::kPosesM, io::NpyArray::from({2, static_cast<std::size_t>(N), 51}, std::span<const float>(m)));
  }
  // A truncated label file.
  {
    const fs::path rec = copyA("_truncated");
    firstView_ = seq.realsense.front().serial;
    const fs::path label = rec / firstView_ / "label_000010.npz";
    QVERIFY(fs::exists(label));
    fs::resize_file(label, fs::file_size(label) / 2);
  }
  // A second dataset whose rig has one camera turned by 2 degrees after calibration.
  root2_ = dir_.path() / "ds2";
  test::copyTree(fs::path(HOCAP_TEST_DATA) / "qa_rel_21", root2_);
  turned_ = seq.realsense[1].serial;
  test::turnCamera(root2_, turned_, 2);

  const auto r = test::runCli({"qa", test::qs(root_), test::qs(root2_), "--json", "--threads", "2", "--report", test::qs(dir_.path() / "report")});
  scanErr_ = r.err;
  QVERIFY2(r.exitCode == 2, qPrintable(r.err));  // the truncated file
  qa_ = nlohmann::json::parse(r.out.toStdString());
}

void TestQaDataset::everyPlantedFaultIsFoundAndRanked() {
  // What the note reports: each recording's score and its first findings.
  for (const auto& r : qa_["recordings"]) {
    qInfo("%7.1f %s", r["score"].get<double>(), fs::path(r["path"].get<std::string>()).filename().c_str());
    for (std::size_t i = 0; i < r["findings"].size() && i < 4; ++i) {
      const auto& f = r["findings"][i];
      qInfo("        %7.1f %s %s %s %d:%d", f["score"].get<double>(), f["kind"].get<std::string>().c_str(), f["track"].get<std::string>().c_str(),
            f.value("serial", "").c_str(), f["frames"][0].get<int>(), f["frames"][1].get<int>());
    }
  }
  QCOMPARE(qa_["recordings"].size(), std::size_t{8});
  const auto* a = recordingAt(qa_, cleanA_);
  const auto* b = recordingAt(qa_, cleanB_);
  QVERIFY(a && b);
  const double cleanScore = std::max(a->at("score").get<double>(), b->at("score").get<double>());
  const auto& recs = qa_["recordings"];
  // The six faulty recordings first, the two clean ones last.
  for (std::size_t i = 0; i < 6; ++i) {
    const auto path = recs[i]["path"].get<std::string>();
    QVERIFY2(path != cleanA_.string() && path != cleanB_.string(), recs.dump(1).c_str());
    QVERIFY2(recs[i]["score"].get<double>() > cleanScore, recs[i].dump(1).c_str());
  }
  const auto K0 = io::loadSequence(cleanA_).sequence->objects[0].id;
  const auto* j = recordingEnding(qa_, "_jitter");
  const auto* l = recordingEnding(qa_, "_label");
  const auto* o = recordingEnding(qa_, "_offset");
  const auto* s = recordingEnding(qa_, "_swap");
  const auto* t = recordingEnding(qa_, "_truncated");
  QVERIFY(j && l && o && s && t);
  QVERIFY2(foundAmongTop(*j, "jitter", K0, 20, 28), j->dump(1).c_str());
  QVERIFY2(foundAmongTop(*l, "label_2d", "right", 30, 40) || foundAmongTop(*l, "label_2d", "left", 30, 40), l->dump(1).c_str());
  QCOMPARE(l->at("findings")[0].value("serial", ""), shiftedView_);
  QVERIFY2(foundAmongTop(*o, "pose_vs_depth", "right", 10, 22), o->dump(1).c_str());
  QVERIFY2(foundAmongTop(*s, "hand_swap", "right", 40, 50), s->dump(1).c_str());
  QVERIFY2(foundAmongTop(*t, "file", firstView_, 10, 11), t->dump(1).c_str());
  const auto* c = recordingAt(qa_, test::sequenceIn(root2_));
  QVERIFY(c);
  QCOMPARE(c->at("findings")[0]["kind"].get<std::string>(), std::string("calibration"));
  QCOMPARE(c->at("findings")[0]["serial"].get<std::string>(), turned_);
  qInfo("false findings on the clean recordings: %zu and %zu (scores %.1f, %.1f)", a->at("findings").size(), b->at("findings").size(),
        a->at("score").get<double>(), b->at("score").get<double>());
  for (const auto* rec : {a, b})
    for (const auto& f : rec->at("findings")) qInfo("  clean: %s", f.dump().c_str());
}

void TestQaDataset::theReportShowsThePlantedStretches() {
  const fs::path report = dir_.path() / "report";
  QVERIFY(fs::exists(report / "index.html"));
  std::ifstream html(report / "index.html");
  const std::string page((std::istreambuf_iterator<char>(html)), {});
  QVERIFY(page.find("_swap") != std::string::npos);
  QVERIFY(page.find("depth_mm_plot.png") != std::string::npos);  // the plots over time
  QVERIFY(page.find(".jpg") != std::string::npos);  // the thumbnails of the worst frames
  // qa_frames.csv of the offset recording: the planted frames fail for the right hand, the
  // frames far from them pass.
  const fs::path offset = cleanA_.string() + "_offset";
  const fs::path csv = offset / io::paths::kProcessed / "qa" / "qa_frames.csv";
  QVERIFY2(fs::exists(csv), csv.c_str());
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  QVERIFY2(header.starts_with("frame,"), header.c_str());
  std::vector<std::string> cols;
  for (std::size_t p = 0, q; p <= header.size(); p = q + 1) {
    q = header.find(',', p);
    if (q == std::string::npos) q = header.size();
    cols.push_back(header.substr(p, q - p));
  }
  const auto right = std::find(cols.begin(), cols.end(), "right") - cols.begin();
  QVERIFY(right < static_cast<long>(cols.size()));
  int failedInside = 0, failedOutside = 0;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> v;
    for (std::size_t p = 0, q; p <= line.size(); p = q + 1) {
      q = line.find(',', p);
      if (q == std::string::npos) q = line.size();
      v.push_back(line.substr(p, q - p));
    }
    const int f = std::stoi(v[0]);
    const bool fail = v[static_cast<std::size_t>(right)].starts_with("fail");
    if (fail && f >= 10 && f < 22) ++failedInside;
    if (fail && (f < 5 || f >= 27)) ++failedOutside;
  }
  QVERIFY2(failedInside >= 10, qPrintable(QString::number(failedInside)));
  QCOMPARE(failedOutside, 0);
}

void TestQaDataset::aSecondScanReusesTheFirst() {
  // Nothing changed: every recording's findings come from processed/qa/, and they are the same.
  const auto again = test::runCli({"qa", test::qs(root_), test::qs(root2_), "--json", "--threads", "2"});
  QCOMPARE(again.exitCode, 2);
  QVERIFY2(again.err.contains("8 of 8 unchanged"), qPrintable(again.err));
  QCOMPARE(nlohmann::json::parse(again.out.toStdString()), qa_);
  // A changed file is scanned again.
  const fs::path jitter = cleanA_.string() + "_jitter";
  fs::last_write_time(jitter / io::paths::kPosesO, fs::last_write_time(jitter / io::paths::kPosesO) + std::chrono::seconds(5));
  const auto third = test::runCli({"qa", test::qs(root_), "--json"});
  QVERIFY2(third.err.contains("6 of 7 unchanged"), qPrintable(third.err));
}

QTEST_APPLESS_MAIN(TestQaDataset)
#include "test_qa_dataset.moc"
