// Whole imports of bags recorded here with librosbag (capture/rig_bag): 8 RealSense streams at
// ~30 Hz with jitter and a dropped message, the HoloLens PV at 15 Hz and head poses at 60 Hz.
// Every image carries which message it is, so each frame's pairing is checked against truth.
#include <QtTest>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "capture/bag_import.h"
#include "capture/bag_reader.h"
#include "capture/rig_bag.h"
#include "io/format_error.h"
#include "io/npy.h"
#include "io/sequence.h"
#include "test_support.h"

using namespace hocap;
using namespace hocap::capture;
namespace fs = std::filesystem;

namespace {

RigBagSpec smallSpec(const fs::path& dir, const std::string& name) {
  RigBagSpec s;
  s.bag = dir / (name + ".bag");
  s.calibration = dir / ("calib_" + name);
  s.seconds = 1.5;  // 45 master messages
  s.width = 320, s.height = 240;
  s.pv_width = 320, s.pv_height = 180;
  return s;
}

BagImportResult importInto(const RigBagSpec& s, const fs::path& out, std::function<void(BagImportOptions&)> tweak = {}) {
  BagImportOptions o;
  o.bag = s.bag;
  o.out = out;
  o.calibration = s.calibration;
  o.objects = {"G01_1"};
  o.threads = 2;
  if (tweak) tweak(o);
  return importBag(o);
}

QString errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

// The master message each kept frame must come from: all but the frame set with the drop.
std::vector<int> expectedMaster(int messages, int dropped) {
  std::vector<int> out;
  for (int i = 0; i < messages; ++i)
    if (i != dropped) out.push_back(i);
  return out;
}

// The PV message nearest to a stamp, from the truth the bag was written with.
int nearestPv(const RigBagTruth& t, std::int64_t stamp) {
  int best = 0;
  for (int i = 1; i < static_cast<int>(t.pv_stamps.size()); ++i)
    if (std::llabs(t.pv_stamps[static_cast<std::size_t>(i)] - stamp) < std::llabs(t.pv_stamps[static_cast<std::size_t>(best)] - stamp)) best = i;
  return best;
}

void checkFrames(const fs::path& seq, const RigBagTruth& truth, const std::vector<int>& masters, bool hololens) {
  for (std::size_t f = 0; f < masters.size(); ++f) {
    const int m = masters[f];
    for (std::size_t c = 0; c < truth.serials.size(); ++c) {
      const auto id = io::frameId(static_cast<int>(f));
      const cv::Mat color = cv::imread((seq / truth.serials[c] / ("color_" + id + ".jpg")).string(), cv::IMREAD_COLOR);
      QVERIFY2(!color.empty(), (truth.serials[c] + " frame " + id).c_str());
      QCOMPARE(readMessageCode(color), m);
      const cv::Mat depth = cv::imread((seq / truth.serials[c] / ("depth_" + id + ".png")).string(), cv::IMREAD_UNCHANGED);
      QCOMPARE(depth.type(), CV_16UC1);
      QCOMPARE(depth.at<std::uint16_t>(3, 3), depthCode(static_cast<int>(c), m));
      QCOMPARE(depth.at<std::uint16_t>(kDepthCodeSize - 1, kDepthCodeSize - 1), depthCode(static_cast<int>(c), m));
    }
    if (hololens) {
      const cv::Mat pv = cv::imread((seq / "hololens_kv5h72" / ("color_" + io::frameId(static_cast<int>(f)) + ".jpg")).string());
      QCOMPARE(readMessageCode(pv), nearestPv(truth, truth.color_stamps[0][static_cast<std::size_t>(m)]));
    }
  }
}

}  // namespace

class TestBagImport : public QObject {
  Q_OBJECT
 private slots:
  void rawColourWithADropAndTheHololens() {
    test::TempDir dir("bag_import_raw");
    RigBagSpec spec = smallSpec(dir.path(), "raw");
    spec.dropped = {{3, 10}};  // camera 3 loses message 10: that frame set is dropped
    const auto truth = writeRigBag(spec);
    const auto r = importInto(spec, dir.path() / "data");
    QCOMPARE(r.num_frames, 44);
    QCOMPARE(r.frames_written, 44);
    QVERIFY(!r.cancelled && !r.resumed);
    QCOMPARE(r.sequence, dir.path() / "data" / "subject_1" / "20231013_160000");
    checkFrames(r.sequence, truth, expectedMaster(45, 10), true);

    // The summary: per stream offsets, the drop, the PV reused at half the rate.
    QCOMPARE(r.summary["dropped"].get<int>(), 1);
    QVERIFY(std::abs(r.summary["fps"].get<double>() - 30.0) < 0.2);
    int seen = 0;
    for (const auto& s : r.summary["streams"]) {
      const auto topic = s["topic"].get<std::string>();
      if (topic == "/" + truth.serials[3] + "/color/image_raw") {
        QCOMPARE(s["frames_without"].get<int>(), 1);
        ++seen;
      }
      if (s["kind"] == "pv") {
        QVERIFY2(s["reused"].get<int>() >= 20, s.dump().c_str());
        QVERIFY(s["offset_max_abs_ms"].get<double>() < 40);
        ++seen;
      }
      QVERIFY2(s["offset_max_abs_ms"].get<double>() < (s["kind"] == "pv" ? 40 : 6.5), s.dump().c_str());
    }
    QCOMPARE(seen, 2);

    // meta.yaml: what HO-Cap's loader needs, and the recording loads with no problem.
    const auto load = io::loadSequence(r.sequence);
    QVERIFY(load.sequence);
    // The only problem: the object's meshes, which a bag does not hold (the import says so).
    for (const auto& p : load.problems) QVERIFY2(p.file.find("/models/G01_1/") != std::string::npos, p.message.c_str());
    QVERIFY(std::any_of(r.notes.begin(), r.notes.end(), [](const std::string& n) { return n.find("models/G01_1") != std::string::npos; }));
    const auto& meta = load.sequence->meta;
    QCOMPARE(meta.num_frames, 44);
    QCOMPARE(meta.rs_width, 320);
    QCOMPARE(meta.pv_width, 320);
    QCOMPARE(meta.pv_height, 180);
    QCOMPARE(meta.rs_serials, truth.serials);
    QCOMPARE(meta.object_ids, std::vector<std::string>{"G01_1"});
    QVERIFY(test::readText(r.sequence / "meta.yaml").find("'043422252387'") != std::string::npos ||
            test::readText(r.sequence / "meta.yaml").find("\"043422252387\"") != std::string::npos);

    // Head poses slerped to each frame's PV image time, against the true head motion.
    const auto poses = io::readNpy(r.sequence / "holo_pv_poses_raw.npy");
    QCOMPARE(poses.shape, (std::vector<std::size_t>{44, 7}));
    const auto v = poses.values<float>();
    const auto masters = expectedMaster(45, 10);
    double worstMm = 0, worstDeg = 0;
    for (std::size_t f = 0; f < 44; ++f) {
      const int pv = nearestPv(truth, truth.color_stamps[0][static_cast<std::size_t>(masters[f])]);
      const auto t = rigHeadPose(truth.pv_stamps[static_cast<std::size_t>(pv)], spec.seed);
      const float* row = v.data() + 7 * f;
      const Eigen::Quaterniond q(row[3], row[0], row[1], row[2]);  // the file is xyzw
      worstDeg = std::max(worstDeg, q.normalized().angularDistance(t.q) * 180 / M_PI);
      worstMm = std::max(worstMm, (Eigen::Vector3d(row[4], row[5], row[6]) - t.t).norm() * 1000);
    }
    qInfo() << "interpolated head poses: worst" << worstMm << "mm" << worstDeg << "deg";
    QVERIFY(worstMm < 0.5);
    QVERIFY(worstDeg < 0.05);
    // The calibration went beside the recording, and the sync record beside the stages'.
    QVERIFY(fs::exists(dir.path() / "data" / "calibration" / "extrinsics" / "extrinsics_20231014.yaml"));
    QVERIFY(fs::exists(r.sequence / "processed" / "import" / "sync.json"));
    QVERIFY(fs::exists(r.sequence / "processed" / "import" / "run.json"));
    // A finished recording is never overwritten.
    QVERIFY(errorOf([&] { importInto(spec, dir.path() / "data"); }).contains("a finished recording is already here"));
  }

  void compressedColourPassesThroughAndMetreDepth() {
    test::TempDir dir("bag_import_compressed");
    RigBagSpec spec = smallSpec(dir.path(), "jpeg");
    spec.compressed_color = true;
    spec.depth_float = true;
    spec.pose_as_transform = true;
    spec.lz4 = true;
    spec.dropped = {{0, 5}};  // the master itself loses a message: one frame fewer
    const auto truth = writeRigBag(spec);
    const auto r = importInto(spec, dir.path() / "data");
    QCOMPARE(r.num_frames, 44);
    checkFrames(r.sequence, truth, expectedMaster(45, 5), true);
    QVERIFY(std::any_of(r.notes.begin(), r.notes.end(), [](const std::string& n) { return n.find("/compressed") != std::string::npos; }));
    // The JPEG files are the camera's own bytes.
    BagReader bag(spec.bag);
    const auto topic = "/" + truth.serials[2] + "/color/image_raw/compressed";
    const auto msg = bag.image(topic, 7);  // message 7 of camera 2 is frame 6 (master message 5 is gone)
    const auto file = io::readFileBytes(r.sequence / truth.serials[2] / "color_000006.jpg");
    QCOMPARE(file.size(), msg.data.size());
    QVERIFY(std::memcmp(file.data(), msg.data.data(), file.size()) == 0);
    // 32FC1 NaN holes are 0 in the PNG.
    const cv::Mat depth = cv::imread((r.sequence / truth.serials[1] / "depth_000000.png").string(), cv::IMREAD_UNCHANGED);
    QVERIFY(cv::countNonZero(depth == 0) > 100);
  }

  void keptGapsAreMarked() {
    test::TempDir dir("bag_import_gaps");
    RigBagSpec spec = smallSpec(dir.path(), "gaps");
    spec.seconds = 1.0;
    spec.hololens = false;
    spec.dropped = {{4, 8}};
    writeRigBag(spec);
    const auto r = importInto(spec, dir.path() / "data", [](BagImportOptions& o) { o.keep_gaps = true; });
    QCOMPARE(r.num_frames, 30);
    QVERIFY(!fs::exists(r.sequence / "hololens_kv5h72"));
    const auto serial = io::loadSequence(r.sequence).sequence->meta.rs_serials[4];
    // The camera lost both its images of frame 8; the other cameras have theirs.
    QVERIFY(!fs::exists(r.sequence / serial / "color_000008.jpg"));
    QVERIFY(!fs::exists(r.sequence / serial / "depth_000008.png"));
    QVERIFY(fs::exists(r.sequence / serial / "depth_000009.png"));
    QVERIFY(fs::exists(r.sequence / io::loadSequence(r.sequence).sequence->meta.rs_serials[0] / "color_000008.jpg"));
    const auto sync = nlohmann::json::parse(test::readText(r.sequence / "processed" / "import" / "sync.json"));
    QCOMPARE(sync["gaps"].size(), std::size_t{2});
    QCOMPARE(sync["gaps"][0]["frame"].get<int>(), 8);
    QCOMPARE(sync["per_frame"]["picks"]["/" + serial + "/color/image_raw"][8].get<int>(), -1);
  }

  void interruptedImportResumes() {
    test::TempDir dir("bag_import_resume");
    RigBagSpec spec = smallSpec(dir.path(), "resume");
    spec.seconds = 3.0;  // 90 frames: checkpoints every 30
    const auto truth = writeRigBag(spec);
    std::atomic<bool> stop{false};
    const auto first = importInto(spec, dir.path() / "data", [&](BagImportOptions& o) {
      o.cancel = &stop;
      o.progress = [&](int done, int, const std::string& what) {
        if (what == "writing frames" && done >= 40) stop = true;
      };
    });
    QVERIFY(first.cancelled);
    QVERIFY(!fs::exists(first.sequence / "meta.yaml"));  // not a recording yet
    QVERIFY(io::loadSequence(first.sequence).problems.size() > 0);
    const auto state = nlohmann::json::parse(test::readText(first.sequence / "processed" / "import" / "state.json"));
    QVERIFY(state["checkpoint"].get<int>() >= 30);
    QVERIFY(!state["finished"].get<bool>());
    // A state.json of another shape (value() threw a type_error) names the file; nothing is lost.
    const fs::path stateFile = first.sequence / "processed" / "import" / "state.json";
    const std::string kept = test::readText(stateFile);
    for (const char* text : {R"({"finished": "no"})", R"({"identity": {}, "num_frames": 4294967386, "checkpoint": 0})", "[1, 2]"}) {
      test::writeText(stateFile, text);
      const auto e = errorOf([&] { importInto(spec, dir.path() / "data"); });
      QVERIFY2(e.contains("state.json"), qPrintable(e));
    }
    test::writeText(stateFile, kept);
    // A run with other options refuses to mix into it.
    QVERIFY(errorOf([&] { importInto(spec, dir.path() / "data", [](BagImportOptions& o) { o.keep_gaps = true; }); })
                .contains("an unfinished import of another bag or with other options"));
    // A file that cannot be written (a folder in its place): the import fails naming it, and
    // its checkpoint never passes that frame. The PV image is the frame's last file: were a
    // failed file counted as written, frame 50 would count as done and the checkpoint reach 51.
    const fs::path blocker = first.sequence / "hololens_kv5h72" / "color_000050.jpg";
    fs::create_directories(blocker);
    const auto failed = errorOf([&] { importInto(spec, dir.path() / "data"); });
    QVERIFY2(failed.contains("color_000050.jpg"), qPrintable(failed));
    const auto afterFailure = nlohmann::json::parse(test::readText(first.sequence / "processed" / "import" / "state.json"));
    QVERIFY(afterFailure["checkpoint"].get<int>() <= 50);
    QVERIFY(!fs::exists(first.sequence / "meta.yaml"));
    fs::remove(blocker);
    const auto second = importInto(spec, dir.path() / "data");
    QVERIFY(second.resumed && !second.cancelled);
    QCOMPARE(second.num_frames, 90);
    QVERIFY(second.frames_written <= 60 && second.frames_written >= 90 - first.frames_written - 20);
    checkFrames(second.sequence, truth, expectedMaster(90, -1), true);
    QVERIFY(fs::exists(second.sequence / "meta.yaml"));
  }

  void badBagsAreRefusedWithTopicAndTime() {
    test::TempDir dir("bag_import_bad");
    RigBagSpec spec = smallSpec(dir.path(), "good");
    spec.seconds = 0.5;
    writeRigBag(spec);
    // Truncated: rosbag needs the index at the end.
    const fs::path cut = dir.path() / "cut.bag";
    {
      const auto bytes = io::readFileBytes(spec.bag);
      std::ofstream(cut, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size() / 2));
    }
    RigBagSpec cutSpec = spec;
    cutSpec.bag = cut;
    QVERIFY(errorOf([&] { importInto(cutSpec, dir.path() / "a"); }).contains("cut.bag"));
    QVERIFY(!fs::exists(dir.path() / "a"));
    // Not a bag at all.
    test::writeText(dir.path() / "text.bag", "hello");
    cutSpec.bag = dir.path() / "text.bag";
    QVERIFY(errorOf([&] { importInto(cutSpec, dir.path() / "a"); }).contains("not a readable ROS 1 bag"));
    // A topic the map names that the bag lacks: named, with what the bag has.
    test::writeText(dir.path() / "map.yaml", "realsense:\n  '043422252387': {color: /cam1/rgb}\n");
    const auto missing = errorOf([&] { importInto(spec, dir.path() / "a", [&](BagImportOptions& o) { o.topic_map = dir.path() / "map.yaml"; }); });
    QVERIFY2(missing.contains("topic /cam1/rgb (color of 043422252387) is not in the bag") && missing.contains("/105322251564/color/image_raw"),
             qPrintable(missing));
    test::writeText(dir.path() / "bad_map.yaml", "realsense:\n  '999': {color: /x}\n");
    QVERIFY(errorOf([&] { importInto(spec, dir.path() / "a", [&](BagImportOptions& o) { o.topic_map = dir.path() / "bad_map.yaml"; }); })
                .contains("bad_map.yaml: realsense.999: not a RealSense serial of the calibration"));
    // An unknown encoding: refused before anything is written, naming topic and time.
    RigBagSpec bayer = smallSpec(dir.path(), "bayer");
    bayer.seconds = 0.5;
    bayer.color_encoding = "bayer_rggb8";
    writeRigBag(bayer);
    const auto enc = errorOf([&] { importInto(bayer, dir.path() / "b"); });
    QVERIFY2(enc.contains("topic /105322251564/color/image_raw at 1697212800.") && enc.contains("unknown colour encoding 'bayer_rggb8'"), qPrintable(enc));
    QVERIFY(!fs::exists(dir.path() / "b"));
    // Stamps going backwards.
    RigBagSpec back = smallSpec(dir.path(), "back");
    back.seconds = 0.5;
    back.swapped = {2, 6};
    writeRigBag(back);
    const auto bw = errorOf([&] { importInto(back, dir.path() / "c"); });
    QVERIFY2(bw.contains("topic /037522251142/color/image_raw: timestamps go backwards at message 7"), qPrintable(bw));
    // A calibration that differs from the one already beside other recordings.
    importInto(spec, dir.path() / "d");
    RigBagSpec other = spec;
    other.calibration = dir.path() / "calib_other";
    other.width = 640, other.height = 480;  // other intrinsics
    other.bag = dir.path() / "other.bag";
    writeRigBag(other);
    QVERIFY(errorOf([&] { importInto(other, dir.path() / "d", [](BagImportOptions& o) { o.sequence_name = "second"; }); })
                .contains("exists and differs from"));
  }
};

QTEST_GUILESS_MAIN(TestBagImport)
#include "test_bag_import.moc"
