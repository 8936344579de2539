// HandLandmarker (MediaPipe Hands through OpenCV dnn) on a real photo: opencv-doc's
// handSrc.jpg, a left hand seen from the palm side, fingers to the right, thumb up. The
// reference pixels were read off the photo by eye on a 10 px grid (not taken from the
// model): fingertips at the centre of the distal pad, about half a finger's width in from the
// end; MCP joints on the finger's axis about 50 px (~1.7 cm here) towards the wrist from the
// finger webs. The model files come from npm @mediapipe/hands (packaging/setup.sh): missing
// files fail the test, naming where they were looked for.
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QtTest>
#include <chrono>
#include <memory>
#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "detect/hand_landmarker.h"
#include "test_support.h"

using namespace hocap;

namespace {
const char* kHandPhoto = "/usr/share/doc/opencv-doc/opencv4/html/handSrc.jpg";
constexpr double kTolerancePx = 12;

struct Reference {
  int joint;
  const char* name;
  double x, y;
};
const Reference kReference[] = {
    {4, "thumb tip", 248, 24},    {8, "index tip", 476, 141},   {12, "middle tip", 524, 259},
    {16, "ring tip", 505, 322},   {20, "little tip", 422, 433}, {5, "index MCP", 268, 182},
    {9, "middle MCP", 274, 250},  {13, "ring MCP", 264, 315},   {17, "little MCP", 243, 379},
};

// A scene without a hand: a chessboard (sharp edges and corners) on a smooth noisy background.
cv::Mat handFreeImage() {
  cv::Mat image(480, 640, CV_8UC3);
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.f, 12.f);
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) {
      const float base = 90 + 0.15f * static_cast<float>(x) + 0.1f * static_cast<float>(y);
      const bool dark = ((x - 120) / 50 + (y - 90) / 50) % 2 == 0 && x >= 120 && x < 520 && y >= 90 && y < 390;
      const float v = dark ? 25.f : base;
      image.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(v + noise(rng)), cv::saturate_cast<uchar>(v + 5 + noise(rng)),
                                            cv::saturate_cast<uchar>(v + 10 + noise(rng)));
    }
  return image;
}

// Not a skip: packaging/setup.sh installs the models, so their absence is a failure whose
// message names every folder that was searched.
std::unique_ptr<detect::HandLandmarker> makeLandmarker(std::string& error) {
  try {
    return std::make_unique<detect::HandLandmarker>();
  } catch (const std::exception& e) {
    error = e.what();
    return nullptr;
  }
}
}  // namespace

class TestHandLandmarker : public QObject {
  Q_OBJECT

 private slots:
  void findsTheHandOfTheRealPhoto() {
    const cv::Mat photo = cv::imread(kHandPhoto);
    QVERIFY2(!photo.empty(), "opencv-doc's handSrc.jpg is missing: packaging/setup.sh installs opencv-doc");
    std::string loadError;
    auto landmarker = makeLandmarker(loadError);
    QVERIFY2(landmarker, loadError.c_str());
    landmarker->detect(photo);  // the first run allocates OpenCV's buffers
    const auto start = std::chrono::steady_clock::now();
    const auto hands = landmarker->detect(photo);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    qInfo("detect: %.0f ms", ms);
    QCOMPARE(hands.size(), std::size_t(1));
    const auto& hand = hands.front();
    QCOMPARE(hand.landmarks.size(), std::size_t(21));
    QVERIFY2(hand.presence > 0.9f, qPrintable(QString("presence %1").arg(hand.presence)));
    QVERIFY(hand.palmScore > 0.5f);
    // A left hand, palm to the camera (MediaPipe itself would say "Right": it assumes mirroring).
    QCOMPARE(QString::fromStdString(hand.handedness), QString("left"));
    QVERIFY(hand.handednessScore > 0.5f);
    double worst = 0;
    for (const auto& r : kReference) {
      const auto& p = hand.landmarks[static_cast<std::size_t>(r.joint)];
      const double error = std::hypot(p.x - r.x, p.y - r.y);
      qInfo("%-11s (%5.1f, %5.1f) vs read off (%3.0f, %3.0f): %4.1f px", r.name, double(p.x), double(p.y), r.x, r.y, error);
      worst = std::max(worst, error);
      QVERIFY2(error < kTolerancePx, qPrintable(QString("%1 is %2 px from where the photo shows it").arg(r.name).arg(error)));
    }
    // Every landmark inside the photo but the wrist, which lies just past its left edge.
    for (std::size_t j = 1; j < 21; ++j) {
      const auto& p = hand.landmarks[j];
      QVERIFY2(p.x > -5 && double(p.x) < photo.cols + 5 && p.y > -5 && double(p.y) < photo.rows + 5, qPrintable(QString("landmark %1 outside").arg(j)));
    }
    qInfo("worst of %d reference joints: %.1f px", int(std::size(kReference)), worst);
  }

  void findsNoHandWhereThereIsNone() {
    std::string loadError;
    auto landmarker = makeLandmarker(loadError);
    QVERIFY2(landmarker, loadError.c_str());
    QCOMPARE(landmarker->detect(handFreeImage()).size(), std::size_t(0));
    QCOMPARE(landmarker->detect(cv::Mat(480, 640, CV_8UC3, cv::Scalar(128, 128, 128))).size(), std::size_t(0));
  }

  void missingModelsNameWhereTheyWereLookedFor() {
    test::TempDir empty("hand_landmarker_empty");
    detect::HandLandmarkerOptions options;
    options.modelDir = empty.path();
    try {
      detect::HandLandmarker landmarker(options);
      QFAIL("no error for a folder without model files");
    } catch (const std::runtime_error& e) {
      QVERIFY2(QString(e.what()).contains(QString::fromStdString(empty.path().string())), e.what());
    }
    qputenv("HOCAP_MEDIAPIPE_DIR", QByteArray::fromStdString(empty.path().string()));
    const auto dirs = detect::mediapipeSearchDirs();
    qunsetenv("HOCAP_MEDIAPIPE_DIR");
    QVERIFY(!dirs.empty());
    QCOMPARE(dirs.front(), empty.path());
  }

  void cliPrintsTheHandAsJson() {
    const auto r = test::runCli({"hands", kHandPhoto, "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto doc = QJsonDocument::fromJson(r.out.toUtf8()).object();
    QCOMPARE(doc["width"].toInt(), 640);
    const auto hands = doc["hands"].toArray();
    QCOMPARE(hands.size(), 1);
    const auto hand = hands[0].toObject();
    QCOMPARE(hand["handedness"].toString(), QString("left"));
    const auto landmarks = hand["landmarks"].toArray();
    QCOMPARE(landmarks.size(), 21);
    const auto tip = landmarks[8].toArray();  // index tip, as in the test above
    QVERIFY(std::hypot(tip[0].toDouble() - 476, tip[1].toDouble() - 141) < kTolerancePx);
    QCOMPARE(hand["world_landmarks"].toArray().size(), 21);
  }

  void cliRejectsAMissingImage() {
    const auto r = test::runCli({"hands", "/nonexistent/hand.png", "--json"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY(r.err.contains("/nonexistent/hand.png"));
  }

  // A JPEG whose header claims 40000 x 40000: refused from the header (OpenCV's decoder threw
  // out of the command), exit 2 naming the file.
  void cliRejectsAHugeImageHeader() {
    test::TempDir dir("hands-huge");
    std::vector<uchar> jpg;
    cv::imencode(".jpg", cv::Mat(16, 16, CV_8UC3, cv::Scalar(1, 2, 3)), jpg);
    for (std::size_t i = 2; i + 9 < jpg.size(); ++i)
      if (jpg[i] == 0xFF && jpg[i + 1] == 0xC0) jpg[i + 5] = jpg[i + 7] = 0x9C, jpg[i + 6] = jpg[i + 8] = 0x40;  // 40000
    const auto file = dir.path() / "huge.jpg";
    std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(jpg.data()), static_cast<std::streamsize>(jpg.size()));
    const auto r = test::runCli({"hands", test::qs(file), "--json"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains(test::qs(file)) && r.err.contains("40000x40000"), qPrintable(r.err));
  }
};

QTEST_GUILESS_MAIN(TestHandLandmarker)
#include "test_hand_landmarker.moc"
