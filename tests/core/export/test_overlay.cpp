// drawLabelOverlay: the image keeps its size, labelled pixels are tinted and the rest is not,
// joints are drawn where the label says, also on an image smaller than the label's.
#include <QtTest>

#include "export/overlay.h"

using namespace hocap;

class TestOverlay : public QObject {
  Q_OBJECT
 private slots:
  void tintsMasksAndDrawsJoints();
  void scalesToASmallerImage();
};

namespace {
io::LabelFrame squareLabel() {
  io::LabelFrame l;
  l.seg_mask = cv::Mat(480, 640, CV_8UC1, cv::Scalar(0));
  l.seg_mask(cv::Rect(100, 100, 80, 60)).setTo(1);
  l.obj_class_inds = {0};
  l.obj_class_names = {"fruit_snacks"};
  for (int j = 0; j < io::kNumHandJoints; ++j) l.hand_joints_2d[0][static_cast<std::size_t>(j)] << 400 + 5 * j, 300;
  return l;
}
}  // namespace

void TestOverlay::tintsMasksAndDrawsJoints() {
  const cv::Mat grey(480, 640, CV_8UC3, cv::Scalar(100, 100, 100));
  const auto l = squareLabel();
  const cv::Mat out = exporting::drawLabelOverlay(grey, l);
  QCOMPARE(out.size(), grey.size());
  QVERIFY(out.at<cv::Vec3b>(105, 170) != cv::Vec3b(100, 100, 100));  // inside the mask (away from the name)
  QCOMPARE(out.at<cv::Vec3b>(20, 20), cv::Vec3b(100, 100, 100));      // far from everything
  QVERIFY(out.at<cv::Vec3b>(300, 450) != cv::Vec3b(100, 100, 100));  // on the hand's joints
  QCOMPARE(grey.at<cv::Vec3b>(105, 170), cv::Vec3b(100, 100, 100));  // the input is left alone
  QCOMPARE(exporting::kHandBones.size(), std::size_t{20});
}

void TestOverlay::scalesToASmallerImage() {
  const cv::Mat grey(240, 320, CV_8UC3, cv::Scalar(100, 100, 100));
  const cv::Mat out = exporting::drawLabelOverlay(grey, squareLabel());
  QCOMPARE(out.size(), grey.size());
  QVERIFY(out.at<cv::Vec3b>(53, 85) != cv::Vec3b(100, 100, 100));   // the mask at half size
  QVERIFY(out.at<cv::Vec3b>(150, 225) != cv::Vec3b(100, 100, 100));  // joints at half size
  QCOMPARE(out.at<cv::Vec3b>(10, 10), cv::Vec3b(100, 100, 100));
}

QTEST_GUILESS_MAIN(TestOverlay)
#include "test_overlay.moc"
