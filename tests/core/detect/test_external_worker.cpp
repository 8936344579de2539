// External workers: small bash workers written into a temporary folder answer, crash, hang and
// print garbage; every misbehaviour costs one request a clear error, later requests complete
// after a restart, and nothing takes long (time-outs of 1 s).
#include <QElapsedTimer>
#include <QtTest>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>

#include "detect/external_worker.h"
#include "detect/worker_protocol.h"
#include "io/image_io.h"
#include "test_support.h"

using namespace hocap;
using nlohmann::json;
namespace fs = std::filesystem;

// The bash workers (a file of their own: moc cannot read raw strings holding shell code).
extern const char* const kAnswering;
extern const char* const kCrashing;
extern const char* const kAlwaysCrashing;
extern const char* const kMute;
extern const char* const kDead;
extern const char* const kFlooding;

namespace {

fs::path writeScript(const fs::path& dir, const std::string& name, const char* text) {
  const fs::path p = dir / name;
  test::writeText(p, std::string("#!/bin/bash\n") + text);  // (no '#' line in a raw string: moc reads it as a directive)
  fs::permissions(p, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec);
  return p;
}

detect::WorkerConfig config(const fs::path& script, detect::WorkerKind kind, std::vector<std::string> extra = {}) {
  detect::WorkerConfig c;
  c.command = {script.string(), detect::kindName(kind)};
  for (auto& e : extra) c.command.push_back(e);
  c.kind = kind;
  c.request_timeout = std::chrono::milliseconds(1000);
  c.handshake_timeout = std::chrono::milliseconds(1000);
  c.kill_grace = std::chrono::milliseconds(200);
  return c;
}

json hands(const fs::path& dir, const std::string& name) { return detect::handLandmarksRequest(dir / (name + ".jpg")); }

}  // namespace

class TestExternalWorker : public QObject {
  Q_OBJECT
 private slots:
  void answersEveryTask();
  void garbageIsReportedPerRequest();
  void hostileAnswerLinesAreErrors();
  void crashIsReportedAndRestarted();
  void hangIsKilledAndRestarted();
  void handshakeFailures();
  void restartLimit();
  void badConfigurationThrows();
  void framesCompleteAroundFailures();
  void validationOfShapes();
  void stderrFloodIsBounded();
  void oversizeLineRestartsTheWorker();
};

void TestExternalWorker::answersEveryTask() {
  test::TempDir dir("external-worker-answers");
  const fs::path d = dir.path();
  io::writeColorJpeg(d / "frame.jpg", cv::Mat(48, 64, CV_8UC3, cv::Scalar(10, 20, 30)));
  cv::Mat mask(48, 64, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(10, 10, 20, 20)).setTo(1);
  io::writeMaskPng(d / "mask_src.png", mask);
  io::writeMaskPng(d / "mask_small.png", cv::Mat(32, 32, CV_8UC1, cv::Scalar(0)));
  const fs::path script = writeScript(d, "answer.sh", kAnswering);

  {
    auto c = config(script, detect::WorkerKind::Segmenter, {(d / "mask_src.png").string(), (d / "mask_small.png").string()});
    c.stderr_log = d / "worker.log";
    detect::ExternalWorker worker(c);
    QVERIFY(!worker.running());
    const auto r = worker.request(detect::segmentRequest(d / "frame.jpg", d / "frame.png", {{30, 20, 1}, {2, 2, 0}},
                                                         d / "out_mask.png"));
    QVERIFY2(r.ok, r.error.c_str());
    QCOMPARE(worker.info().name, std::string("test-worker"));
    QCOMPARE(worker.info().version, std::string("0.1"));
    QCOMPARE(detect::answerMask(r.answer), d / "out_mask.png");
    QCOMPARE(io::readMaskImage(d / "out_mask.png").at<unsigned char>(15, 15), 1);

    // The mask file is checked: missing, or not the image's size.
    io::writeColorJpeg(d / "nomask.jpg", cv::Mat(48, 64, CV_8UC3, cv::Scalar(0)));
    io::writeColorJpeg(d / "badmask.jpg", cv::Mat(48, 64, CV_8UC3, cv::Scalar(0)));
    auto missing = worker.request(detect::segmentRequest(d / "nomask.jpg", d / "x.png", {}, d / "m1.png"));
    QVERIFY(!missing.ok);
    QVERIFY2(missing.error.starts_with("mask file is missing"), missing.error.c_str());
    auto small = worker.request(detect::segmentRequest(d / "badmask.jpg", d / "x.png", {}, d / "m2.png"));
    QVERIFY(!small.ok);
    QVERIFY2(small.error == "mask is 32x32, the image 64x48", small.error.c_str());
    QCOMPARE(worker.restarts(), 0);
  }
  // The worker's stderr went to the log.
  QVERIFY(test::readText(d / "worker.log").find("starting") != std::string::npos);

  {
    detect::ExternalWorker worker(config(script, detect::WorkerKind::PoseEstimator));
    Eigen::Matrix3d K;
    K << 600, 0, 320, 0, 600, 240, 0, 0, 1;
    const auto r = worker.request(detect::poseRequest(d / "frame.jpg", d / "frame.png", d / "mask_src.png", K, d / "mesh.obj"));
    QVERIFY2(r.ok, r.error.c_str());
    const Eigen::Matrix4d T = detect::answerPose(r.answer);
    QCOMPARE(T(0, 1), -1.0);
    QCOMPARE(T(2, 3), 0.7);
  }
  {
    detect::ExternalWorker worker(config(script, detect::WorkerKind::HandLandmarker));
    const auto r = worker.request(hands(d, "frame"));
    QVERIFY2(r.ok, r.error.c_str());
    const auto h = detect::answerHands(r.answer);
    QCOMPARE(h.size(), std::size_t(1));
    QCOMPARE(h[0].side, std::string("right"));
    QCOMPARE(h[0].landmarks[20].x(), 30.5);
    QCOMPARE(h[0].landmarks[20].y(), 60.0);
  }
}

void TestExternalWorker::garbageIsReportedPerRequest() {
  test::TempDir dir("external-worker-garbage");
  const fs::path d = dir.path();
  detect::ExternalWorker worker(config(writeScript(d, "answer.sh", kAnswering), detect::WorkerKind::HandLandmarker));
  auto r = worker.request(hands(d, "garbage"));
  QVERIFY(!r.ok);
  QVERIFY2(r.error == "answer is not JSON: Traceback (most recent call last): oops", r.error.c_str());
  r = worker.request(hands(d, "wrongid"));
  QVERIFY(!r.ok);
  QVERIFY2(r.error.starts_with("answer has id 7, expected 2"), r.error.c_str());
  r = worker.request(hands(d, "nokeys"));
  QVERIFY2(r.error == "answer lacks \"hands\" (an array)", r.error.c_str());
  r = worker.request(hands(d, "shape"));
  QVERIFY2(r.error == "hands[0].landmarks is not 21 [u, v] pairs of numbers", r.error.c_str());
  r = worker.request(hands(d, "fail"));
  QVERIFY2(r.error == "worker error: no object in view", r.error.c_str());
  // The same process goes on answering, and a worker chatty on stderr cannot block.
  r = worker.request(hands(d, "chatty"));
  QVERIFY2(r.ok, r.error.c_str());
  QCOMPARE(worker.stderrTail().size(), std::size_t(2048));
  r = worker.request(hands(d, "fine"));
  QVERIFY2(r.ok, r.error.c_str());
  QCOMPARE(worker.restarts(), 0);
}

// An id of 2^64 - 1 read as long long is -1: taken for a late answer and skipped, the request
// then waited out its time-out. 100000 nested brackets parsed (nlohmann's parser does not
// recurse) and then overflowed the stack in the error message's dump(). Both are answers of
// this request, wrong ones.
void TestExternalWorker::hostileAnswerLinesAreErrors() {
  test::TempDir dir("external-worker-hostile");
  const fs::path d = dir.path();
  detect::ExternalWorker worker(config(writeScript(d, "answer.sh", kAnswering), detect::WorkerKind::HandLandmarker));
  // The error is the id's, not a time-out's: the answer was taken as this request's.
  auto r = worker.request(hands(d, "hugeid"));
  QVERIFY(!r.ok);
  QVERIFY2(r.error.starts_with("answer has id 18446744073709551615, expected"), r.error.c_str());
  r = worker.request(hands(d, "deep"));
  QVERIFY(!r.ok);
  QVERIFY2(r.error.starts_with("answer is not JSON: [[[["), r.error.c_str());
  QVERIFY(!detect::parseAnswerLine(std::string(100000, '[') + std::string(100000, ']')));
  QVERIFY(!detect::parseAnswerLine(R"({"id": 1, "ok": true, "pose": [[1e400]]})"));
  QVERIFY(detect::isLateAnswer(json{{"id", 3}}, 5) && !detect::isLateAnswer(json{{"id", 5}}, 5));
  QVERIFY(!detect::isLateAnswer(json::parse(R"({"id": 18446744073709551615})"), 5) && detect::isLateAnswer(json{{"id", -2}}, 5));
  // The same process answers the next request.
  r = worker.request(hands(d, "fine"));
  QVERIFY2(r.ok, r.error.c_str());
}

void TestExternalWorker::crashIsReportedAndRestarted() {
  test::TempDir dir("external-worker-crash");
  const fs::path d = dir.path();
  detect::ExternalWorker worker(config(writeScript(d, "crash.sh", kCrashing), detect::WorkerKind::HandLandmarker));
  auto r = worker.request(hands(d, "a"));
  QVERIFY2(r.ok, r.error.c_str());
  r = worker.request(hands(d, "b"));
  QVERIFY(!r.ok);
  QVERIFY2(r.error.starts_with("worker crashed (exit 1)"), r.error.c_str());
  QVERIFY2(r.error.find("segmentation fault in model") != std::string::npos, r.error.c_str());
  QVERIFY(!worker.running());
  r = worker.request(hands(d, "c"));  // a fresh process
  QVERIFY2(r.ok, r.error.c_str());
  QCOMPARE(worker.restarts(), 1);
  // The answering worker crashing mid-stream: same story.
  detect::ExternalWorker other(config(writeScript(d, "answer.sh", kAnswering), detect::WorkerKind::HandLandmarker));
  r = other.request(hands(d, "crash"));
  QVERIFY2(r.error == "worker crashed (exit 1): out of GPU memory", r.error.c_str());
  r = other.request(hands(d, "fine"));
  QVERIFY2(r.ok, r.error.c_str());
}

void TestExternalWorker::hangIsKilledAndRestarted() {
  test::TempDir dir("external-worker-hang");
  const fs::path d = dir.path();
  detect::ExternalWorker worker(config(writeScript(d, "answer.sh", kAnswering), detect::WorkerKind::HandLandmarker));
  QVERIFY2(worker.start().empty(), "start");
  QElapsedTimer t;
  t.start();
  auto r = worker.request(hands(d, "hang"));
  QVERIFY(!r.ok);
  QVERIFY2(r.error.starts_with("no answer within 1 s"), r.error.c_str());
  QVERIFY2(t.elapsed() < 3000, std::to_string(t.elapsed()).c_str());
  QVERIFY(!worker.running());
  r = worker.request(hands(d, "fine"));
  QVERIFY2(r.ok, r.error.c_str());
  QCOMPARE(worker.restarts(), 1);
}

void TestExternalWorker::handshakeFailures() {
  test::TempDir dir("external-worker-handshake");
  const fs::path d = dir.path();
  {
    detect::ExternalWorker worker(config(writeScript(d, "dead.sh", kDead), detect::WorkerKind::Segmenter));
    const auto r = worker.request(detect::handLandmarksRequest(d / "a.jpg"));
    QVERIFY(!r.ok);
    QVERIFY2(r.error == "worker handshake failed: worker exited (exit 3): cannot load weights", r.error.c_str());
  }
  {
    detect::ExternalWorker worker(config(writeScript(d, "mute.sh", kMute), detect::WorkerKind::Segmenter));
    QElapsedTimer t;
    t.start();
    const std::string error = worker.start();
    QVERIFY2(error == "worker handshake failed: no \"ready\" within 1 s", error.c_str());
    QVERIFY(t.elapsed() < 3000);
  }
  {
    // A hand landmarker offered where a segmenter was asked for.
    auto c = config(writeScript(d, "answer.sh", kAnswering), detect::WorkerKind::Segmenter);
    c.command[1] = "hand_landmarker";
    detect::ExternalWorker worker(c);
    const std::string error = worker.start();
    QVERIFY2(error == "worker handshake failed: worker is a hand_landmarker, a segmenter was asked for", error.c_str());
  }
}

void TestExternalWorker::restartLimit() {
  test::TempDir dir("external-worker-limit");
  const fs::path d = dir.path();
  {
    // Crashes on every other request: restarted each time, as every restart gives an answer.
    auto c = config(writeScript(d, "crash.sh", kCrashing), detect::WorkerKind::HandLandmarker);
    c.max_restarts = 2;
    detect::ExternalWorker worker(c);
    int ok = 0;
    for (int i = 0; i < 8; ++i) ok += worker.request(hands(d, "x")).ok;
    QCOMPARE(ok, 4);
    QCOMPARE(worker.restarts(), 3);
  }
  {
    // Crashes on every request: after two restarts in a row without an answer it is given up.
    auto c = config(writeScript(d, "always.sh", kAlwaysCrashing), detect::WorkerKind::HandLandmarker);
    c.max_restarts = 2;
    detect::ExternalWorker worker(c);
    std::vector<std::string> errors;
    for (int i = 0; i < 6; ++i) {
      const auto r = worker.request(hands(d, "x"));
      QVERIFY(!r.ok);
      errors.push_back(r.error);
    }
    QCOMPARE(worker.restarts(), 2);
    QVERIFY2(errors[0].starts_with("worker crashed (exit 1)"), errors[0].c_str());
    QVERIFY2(errors.back().starts_with("worker disabled after 2 restarts in a row without an answer (last: worker crashed (exit 1)"),
             errors.back().c_str());
  }
}

void TestExternalWorker::badConfigurationThrows() {
  detect::WorkerConfig c;
  c.command = {"hocap-no-such-sam2-worker", "--gpu"};
  try {
    detect::ExternalWorker worker(c);
    QFAIL("no exception");
  } catch (const std::invalid_argument& e) {
    QVERIFY2(std::string(e.what()) == "worker command not found on PATH: 'hocap-no-such-sam2-worker'", e.what());
  }
  c.command = {"/nonexistent/sam2_worker.py"};
  QVERIFY_THROWS_EXCEPTION(std::invalid_argument, detect::ExternalWorker{c});
  c.command = {};
  QVERIFY_THROWS_EXCEPTION(std::invalid_argument, detect::ExternalWorker{c});
  c.command = {"bash"};  // found on PATH
  detect::ExternalWorker ok(c);
  QVERIFY(ok.executable().ends_with("/bash"));
}

void TestExternalWorker::framesCompleteAroundFailures() {
  test::TempDir dir("external-worker-frames");
  const fs::path d = dir.path();
  detect::ExternalWorker worker(config(writeScript(d, "answer.sh", kAnswering), detect::WorkerKind::HandLandmarker));
  std::vector<detect::FrameRequest> requests;
  const char* names[] = {"f0", "f1", "hang", "garbage", "crash", "f5", "f6"};
  for (int f = 0; f < 7; ++f) requests.push_back({f, hands(d, names[f])});
  int calls = 0;
  QElapsedTimer t;
  t.start();
  const auto results = detect::runFrameRequests(worker, requests, [&](int done, int total) {
    ++calls;
    QCOMPARE(total, 7);
    QCOMPARE(done, calls);
  });
  QVERIFY2(t.elapsed() < 5000, std::to_string(t.elapsed()).c_str());
  QCOMPARE(results.size(), std::size_t(7));
  QCOMPARE(calls, 7);
  for (int f : {0, 1, 5, 6}) QVERIFY2(results[static_cast<std::size_t>(f)].result.ok, results[static_cast<std::size_t>(f)].result.error.c_str());
  QCOMPARE(results[2].frame, 2);
  QVERIFY(results[2].result.error.starts_with("no answer within 1 s"));
  QVERIFY(results[3].result.error.starts_with("answer is not JSON"));
  QVERIFY(results[4].result.error.starts_with("worker crashed (exit 1)"));
  QCOMPARE(worker.restarts(), 2);

  std::atomic<bool> cancel{true};
  const auto none = detect::runFrameRequests(worker, requests, {}, &cancel);
  QCOMPARE(none.size(), std::size_t(7));
  QCOMPARE(none[0].result.error, std::string("cancelled"));
}

void TestExternalWorker::validationOfShapes() {
  const json req = {{"id", 4}, {"task", "estimate_pose"}};
  auto answer = [](json pose) { return json{{"id", 4}, {"ok", true}, {"pose", pose}}; };
  const json eye = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  QCOMPARE(detect::validateAnswer(req, answer(eye)), std::string());
  QCOMPARE(detect::validateAnswer(req, answer({{1, 0, 0}})), std::string("\"pose\" is not a 4x4 array of numbers"));
  json scaled = eye;
  scaled[0][0] = 2;
  QCOMPARE(detect::validateAnswer(req, answer(scaled)), std::string("\"pose\" rotation is not a rotation"));
  json lastRow = eye;
  lastRow[3][0] = 1;
  QCOMPARE(detect::validateAnswer(req, answer(lastRow)), std::string("\"pose\" last row is not [0, 0, 0, 1]"));
  QCOMPARE(detect::validateAnswer(req, json{{"id", 4}, {"pose", eye}}), std::string("answer lacks \"ok\" (true or false)"));
  QCOMPARE(detect::validateAnswer(req, json::array()), std::string("answer is not a JSON object: []"));
  const json handsReq = {{"id", 1}, {"task", "hand_landmarks"}};
  json lm = json::array();
  for (int i = 0; i < 21; ++i) lm.push_back({i, i});
  const json two = {{"id", 1}, {"ok", true}, {"hands", {{{"side", "left"}, {"score", 0.5}, {"landmarks", lm}}, {{"side", "left"}, {"score", 0.7}, {"landmarks", lm}}}}};
  QCOMPARE(detect::validateAnswer(handsReq, two), std::string("two left hands"));
  detect::WorkerInfo info;
  QCOMPARE(detect::validateReady(json{{"ready", {{"name", "x"}, {"version", "1"}, {"kind", "sam3"}}}}, detect::WorkerKind::Segmenter, info),
           std::string("handshake names an unknown kind \"sam3\""));
  QCOMPARE(detect::helloMessage(detect::WorkerKind::PoseEstimator).dump(), std::string("{\"hello\":{\"kind\":\"pose_estimator\",\"protocol\":1}}"));
}

// stderr without end: the request still times out on time (each drain reads a bounded
// amount, then the poll that keeps the deadline runs again), and the log stops at its cap
// with a line saying so; a 100 MB burst before a good answer costs nothing but the log's rest.
void TestExternalWorker::stderrFloodIsBounded() {
  test::TempDir dir("external-worker-flood");
  const fs::path d = dir.path();
  auto c = config(writeScript(d, "flood.sh", kFlooding), detect::WorkerKind::HandLandmarker);
  c.stderr_log = d / "worker.log";
  c.request_timeout = std::chrono::milliseconds(20000);
  {
    detect::ExternalWorker worker(c);
    QElapsedTimer t;
    t.start();
    auto r = worker.request(hands(d, "flood"));
    QVERIFY2(r.ok, r.error.c_str());
    QVERIFY2(t.elapsed() < 15000, std::to_string(t.elapsed()).c_str());
    QCOMPARE(worker.stderrTail().size(), std::size_t(2048));  // the burst's last 2 KiB only
    QVERIFY(worker.stderrTail().ends_with("yy\n"));
  }
  const auto logged = fs::file_size(d / "worker.log");
  QVERIFY2(logged < detect::ExternalWorker::kMaxStderrLog + 200, std::to_string(logged).c_str());
  QVERIFY(logged >= detect::ExternalWorker::kMaxStderrLog);
  std::ifstream log(d / "worker.log");
  log.seekg(static_cast<std::streamoff>(detect::ExternalWorker::kMaxStderrLog));
  std::string note;
  std::getline(log, note);
  std::getline(log, note);
  QVERIFY2(note.find("the rest is not logged") != std::string::npos, note.c_str());

  c.request_timeout = std::chrono::milliseconds(1500);
  detect::ExternalWorker worker(c);
  QVERIFY2(worker.start().empty(), "start");
  QElapsedTimer t;
  t.start();
  const auto r = worker.request(hands(d, "forever"));
  QVERIFY2(r.error.starts_with("no answer within 1.5 s"), r.error.c_str());
  QVERIFY2(t.elapsed() < 6000, std::to_string(t.elapsed()).c_str());
  QCOMPARE(worker.stderrTail().size(), std::size_t(2048));
  QVERIFY(worker.stderrTail().find("stderr without end") != std::string::npos);
}

// A line longer than any answer may be (70 MB): read in one linear pass (not rescanned from its
// start after every read), then the worker is stopped (the rest of the line would be read as
// the next answers) and a fresh one answers the next request.
void TestExternalWorker::oversizeLineRestartsTheWorker() {
  test::TempDir dir("external-worker-hugeline");
  const fs::path d = dir.path();
  auto c = config(writeScript(d, "flood.sh", kFlooding), detect::WorkerKind::HandLandmarker);
  c.request_timeout = std::chrono::milliseconds(20000);
  detect::ExternalWorker worker(c);
  QElapsedTimer t;
  t.start();
  auto r = worker.request(hands(d, "hugeline"));
  QVERIFY(!r.ok);
  QVERIFY2(r.error == "answer line longer than 64 MiB: worker stopped, restarted for the next request", r.error.c_str());
  QVERIFY2(t.elapsed() < 15000, std::to_string(t.elapsed()).c_str());
  QVERIFY(!worker.running());
  r = worker.request(hands(d, "fine"));
  QVERIFY2(r.ok, r.error.c_str());
  QCOMPARE(worker.restarts(), 1);
}

QTEST_GUILESS_MAIN(TestExternalWorker)
#include "test_external_worker.moc"
