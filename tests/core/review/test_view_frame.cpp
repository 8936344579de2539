// A feed at one frame for the camera grid: decoded at 1/2 with the label layers, drawn over
// it, and broken files reported per view-frame instead of thrown.
#include <QTemporaryDir>
#include <QtTest>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/annotation_files.h"
#include "review/view_frame.h"
#include "test_review_fixture.h"

namespace fs = std::filesystem;
using namespace hocap;

class TestViewFrame : public QObject {
  Q_OBJECT
 private slots:
  void readsReducedWithLayers();
  void composesTheChosenLayers();
  void hololensFeed();
  void brokenFilesAreNamed();
  void imagesLargerThanTheCameraAreNamed();
};

void TestViewFrame::readsReducedWithLayers() {
  io::Problems problems;
  const auto data = testing::openAnnotated(problems);
  QVERIFY(data);
  QCOMPARE(data->numViews(), 9);
  const auto f = review::readViewFrame(*data, 0, 5, 2, review::kMasks | review::kKeypoints | review::kMeshes | review::kDepth);
  QVERIFY2(f.error.empty(), f.error.c_str());
  QCOMPARE(f.color.cols, 320);
  QCOMPARE(f.color.rows, 240);
  QCOMPARE(f.labelSource, std::string("labels"));
  QCOMPARE(f.labels.size(), f.color.size());
  QCOMPARE(f.depth.size(), f.color.size());
  QCOMPARE(f.meshLabels.size(), f.color.size());
  // The label file's mask, shrunk: the same values, about a quarter of the pixels.
  const auto label = io::readLabelFrame(data->sequence().labelPath(data->camera(0).serial, 5));
  QVERIFY(cv::countNonZero(label.seg_mask) > 100);
  const double ratio = double(cv::countNonZero(f.labels)) / cv::countNonZero(label.seg_mask);
  QVERIFY2(ratio > 0.2 && ratio < 0.3, qPrintable(QString::number(ratio)));
  // The projected meshes cover the objects' masks (same poses): mostly the same pixels.
  const cv::Mat objects = (f.labels >= 1) & (f.labels <= 4);
  const cv::Mat both = objects & (f.meshLabels > 0);
  QVERIFY(cv::countNonZero(objects) > 0);
  QVERIFY(cv::countNonZero(both) > 0.7 * cv::countNonZero(objects));
  // Joints in the reduced image: half the label's pixel positions.
  bool anyHand = false;
  for (int s = 0; s < 2; ++s) {
    if (f.joints[static_cast<std::size_t>(s)].empty()) continue;
    anyHand = true;
    const auto& j0 = label.hand_joints_2d[static_cast<std::size_t>(s)][0];
    const auto& p = f.joints[static_cast<std::size_t>(s)][0];
    if (j0(0) < 0) continue;
    QVERIFY(std::abs(p.x - (static_cast<double>(j0(0)) + 0.5) / 2 + 0.5) < 1e-3);
  }
  QVERIFY(anyHand);
}

void TestViewFrame::composesTheChosenLayers() {
  io::Problems problems;
  const auto data = testing::openAnnotated(problems);
  const review::Layers all = review::kMasks | review::kKeypoints | review::kMeshes | review::kDepth;
  const auto f = review::readViewFrame(*data, 0, 5, 2, all);
  const cv::Mat plain = review::composeViewFrame(f, 0);
  QCOMPARE(cv::norm(plain, f.color, cv::NORM_INF), 0.0);
  const cv::Mat masks = review::composeViewFrame(f, review::kMasks);
  cv::Mat diff;
  cv::absdiff(masks, plain, diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  // Tinted where the labels are, untouched elsewhere.
  QVERIFY(cv::countNonZero(diff > 10) > 0.5 * cv::countNonZero(f.labels));
  QCOMPARE(cv::countNonZero((diff > 0) & (f.labels == 0)), 0);
  const cv::Mat depth = review::composeViewFrame(f, review::kDepth);
  QVERIFY(cv::norm(depth, plain, cv::NORM_L1) > 0);
  const cv::Mat keys = review::composeViewFrame(f, review::kKeypoints);
  QVERIFY(cv::norm(keys, plain, cv::NORM_L1) > 0);
}

void TestViewFrame::hololensFeed() {
  io::Problems problems;
  const auto data = testing::openAnnotated(problems);
  const int holo = data->numViews() - 1;
  QVERIFY(data->isHoloLens(holo));
  QVERIFY(data->worldFromCam(holo, 3).has_value());
  const auto f = review::readViewFrame(*data, holo, 3, 4, review::kMasks | review::kMeshes);
  QVERIFY2(f.error.empty(), f.error.c_str());
  QCOMPARE(f.color.cols, 320);
  QCOMPARE(f.color.rows, 180);
  QVERIFY(f.labels.empty());  // HO-Cap has no labels for the HoloLens
  QVERIFY(cv::countNonZero(f.meshLabels) > 0);
}

void TestViewFrame::brokenFilesAreNamed() {
  QTemporaryDir tmp;
  const fs::path src = testing::annotatedSequence();
  const fs::path root = fs::path(tmp.path().toStdString()) / "root";
  fs::copy(src.parent_path().parent_path(), root, fs::copy_options::recursive);
  const fs::path seq = root / src.parent_path().filename() / src.filename();
  io::Problems problems;
  auto data = review::ReviewData::open(seq, {}, problems);
  QVERIFY(data);
  const auto serial = data->camera(0).serial;
  fs::resize_file(seq / serial / "color_000002.jpg", 3000);
  { std::ofstream(seq / serial / "color_000003.jpg") << "not an image"; }
  fs::remove(seq / serial / "color_000004.jpg");
  { std::ofstream(seq / serial / "label_000005.npz") << "PK garbage"; }
  const review::Layers layers = review::kMasks | review::kKeypoints;
  const auto truncated = review::readViewFrame(*data, 0, 2, 2, layers);
  QVERIFY2(truncated.error.find("color_000002.jpg: JPEG is truncated") != std::string::npos, truncated.error.c_str());
  QVERIFY(truncated.color.empty());
  QVERIFY(review::composeViewFrame(truncated, layers).empty());
  QVERIFY(review::readViewFrame(*data, 0, 3, 2, layers).error.find("not a JPEG") != std::string::npos);
  QVERIFY(review::readViewFrame(*data, 0, 4, 2, layers).error.find("color_000004.jpg: file is missing") != std::string::npos);
  const auto badLabel = review::readViewFrame(*data, 0, 5, 2, layers);
  QVERIFY2(badLabel.error.find("label_000005.npz") != std::string::npos, badLabel.error.c_str());
  QVERIFY(!badLabel.color.empty());  // the picture still shows, without its labels
}

// A colour image larger than its camera, and a depth PNG whose header claims 40000 x 30000:
// refused from the header (never decoded, never allocated), each named in the view-frame's
// error while the rest of the feed shows.
void TestViewFrame::imagesLargerThanTheCameraAreNamed() {
  QTemporaryDir tmp;
  const fs::path src = testing::annotatedSequence();
  const fs::path root = fs::path(tmp.path().toStdString()) / "root";
  fs::copy(src.parent_path().parent_path(), root, fs::copy_options::recursive);
  const fs::path seq = root / src.parent_path().filename() / src.filename();
  io::Problems problems;
  auto data = review::ReviewData::open(seq, {}, problems);
  QVERIFY(data);
  const auto& cam = data->camera(0);
  cv::imwrite((seq / cam.serial / "color_000001.jpg").string(), cv::Mat(cam.height * 2, cam.width * 2, CV_8UC3, cv::Scalar(9, 9, 9)));
  const auto big = review::readViewFrame(*data, 0, 1, 2, 0);
  QVERIFY2(big.error.find("color_000001.jpg: image of " + std::to_string(cam.width * 2) + "x" + std::to_string(cam.height * 2) +
                          " is larger than its camera's") != std::string::npos,
           big.error.c_str());
  QVERIFY(big.color.empty());
  // The Problems dock's row: the file's whole path, the frame.
  QCOMPARE(big.problems.size(), std::size_t(1));
  QCOMPARE(big.problems[0].file, (seq / cam.serial / "color_000001.jpg").string());
  QCOMPARE(big.problems[0].frame, 1);

  std::vector<uchar> png;
  cv::imencode(".png", cv::Mat(4, 4, CV_16UC1, cv::Scalar(600)), png);
  for (int k = 0; k < 4; ++k) png[static_cast<std::size_t>(16 + k)] = static_cast<uchar>(40000u >> (24 - 8 * k));
  for (int k = 0; k < 4; ++k) png[static_cast<std::size_t>(20 + k)] = static_cast<uchar>(30000u >> (24 - 8 * k));
  std::ofstream(seq / cam.serial / "depth_000002.png", std::ios::binary).write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  const auto depth = review::readViewFrame(*data, 0, 2, 2, review::kDepth);
  QVERIFY2(depth.error.find("depth_000002.png: image of 40000x30000 is larger than its camera's") != std::string::npos, depth.error.c_str());
  QVERIFY(!depth.color.empty());
}

QTEST_GUILESS_MAIN(TestViewFrame)
#include "test_view_frame.moc"
