// KeypointTriangulator on real images, not on our own projections: opencv-doc's stereo chessboard
// pairs (the ones OpenCV's stereo_calib sample uses, 9x6 inner corners). The rig is calibrated
// with OpenCV from all pairs but one; the held-out pair's corners, triangulated by us, must
// form the board again: flat, with the squares' size between neighbours, and where OpenCV's
// own DLT puts it from the same pixels. The board's true square size is unknown, so one square
// is called 25 mm; every figure is relative to it.
#include <QtTest>
#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "hands/keypoint_triangulator.h"

using namespace hocap;

namespace {
const std::filesystem::path kData = "/usr/share/doc/opencv-doc/examples/data";
const cv::Size kBoard(9, 6);  // inner corners per row, rows
constexpr int kCorners = 9 * 6;
constexpr double kSquare = 0.025;  // m, by convention (see above)
// Pair 10 is not shipped. Pair 12 is held out: the board fills a middle part of both images.
const std::vector<std::string> kPairs = {"01", "02", "03", "04", "05", "06", "07", "08", "09", "11", "12", "13", "14"};
const std::string kHeldOut = "12";

bool detect(const std::filesystem::path& file, std::vector<cv::Point2f>& corners, cv::Size& size) {
  const cv::Mat image = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
  if (image.empty()) return false;
  size = image.size();
  if (!cv::findChessboardCorners(image, kBoard, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) return false;
  // The refinement's window scales with the board in this image: a half-width of 0.3 of the
  // smallest square (6 to 11 px here, 21 to 37 px squares). A larger window averages more edge
  // pixels, but from about 0.37 corners at the board's border drift by pixels (the calibration's
  // RMS doubles); one fixed size is too small for the near boards or too large for the far ones.
  double square = std::numeric_limits<double>::max();
  for (int i = 0; i < kCorners; ++i) {
    if ((i + 1) % kBoard.width) square = std::min(square, double(cv::norm(corners[size_t(i + 1)] - corners[size_t(i)])));
    if (i + kBoard.width < kCorners)
      square = std::min(square, double(cv::norm(corners[size_t(i + kBoard.width)] - corners[size_t(i)])));
  }
  const int halfWindow = std::max(2, int(std::lround(0.3 * square)));
  cv::cornerSubPix(image, corners, cv::Size(halfWindow, halfWindow), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
  return true;
}

// The detector orders a 9x6 board up to a half turn; the two images of a pair must agree, or
// every correspondence is wrong. The rig's baseline is short, so the first-to-last corner
// direction is nearly the same in both when they agree.
void alignOrder(const std::vector<cv::Point2f>& left, std::vector<cv::Point2f>& right) {
  const cv::Point2f a = left.back() - left.front(), b = right.back() - right.front();
  if (a.dot(b) < 0) std::reverse(right.begin(), right.end());
}

Eigen::Matrix3d toEigen(const cv::Mat& m) {
  Eigen::Matrix3d e;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) e(r, c) = m.at<double>(r, c);
  return e;
}

// Pinhole pixels of detected (distorted) corners: PinholeCamera has no distortion, so the lens
// model is taken out here, keeping pixel units through P = K.
std::vector<Eigen::Vector2d> undistorted(const std::vector<cv::Point2f>& corners, const cv::Mat& K, const cv::Mat& dist) {
  std::vector<cv::Point2f> out;
  cv::undistortPoints(corners, out, K, dist, cv::noArray(), K);
  std::vector<Eigen::Vector2d> px;
  for (const auto& p : out) px.emplace_back(p.x, p.y);
  return px;
}
}  // namespace

class TestTriangulationReal : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void heldOutBoardIsFlatWithItsSquareSize();
  void aBadThirdViewDropsOut_data();
  void aBadThirdViewDropsOut();

 private:
  std::vector<geometry::PinholeCamera> cameras_;  // left at the origin, right
  std::vector<Eigen::Vector2d> left_, right_;     // the held-out pair, undistorted
  std::vector<Eigen::Vector3d> board_;            // the held-out corners triangulated from both
  std::vector<Eigen::Vector3d> dlt_;              // the same by cv::triangulatePoints
};

void TestTriangulationReal::initTestCase() {
  if (!std::filesystem::exists(kData / "left01.jpg")) QSKIP("opencv-doc's stereo chessboard images are not installed");
  std::vector<cv::Point3f> objectCorners;
  for (int r = 0; r < kBoard.height; ++r)
    for (int c = 0; c < kBoard.width; ++c) objectCorners.emplace_back(float(c * kSquare), float(r * kSquare), 0.f);

  std::vector<std::vector<cv::Point3f>> objects;
  std::vector<std::vector<cv::Point2f>> lefts, rights;
  std::vector<cv::Point2f> heldLeft, heldRight;
  cv::Size size;
  for (const auto& pair : kPairs) {
    std::vector<cv::Point2f> l, r;
    cv::Size sl, sr;
    if (!detect(kData / ("left" + pair + ".jpg"), l, sl) || !detect(kData / ("right" + pair + ".jpg"), r, sr)) {
      qInfo("pair %s: the board was not found in both images", pair.c_str());
      continue;
    }
    QCOMPARE(sl, sr);
    size = sl;
    alignOrder(l, r);
    if (pair == kHeldOut) {
      heldLeft = l, heldRight = r;
      continue;
    }
    objects.push_back(objectCorners);
    lefts.push_back(l);
    rights.push_back(r);
  }
  QVERIFY2(heldLeft.size() == kCorners, "the held-out pair's board was not found");
  QVERIFY2(objects.size() >= 8, qPrintable(QString::number(objects.size())));

  cv::Mat K1, D1, K2, D2, R, T, E, F;
  std::vector<cv::Mat> rv, tv;
  // k3 fixed at 0, OpenCV's advice for lenses that are not fisheye: twelve views of a 640x480
  // image do not determine the sixth-order term, which only trades off against k1 and k2.
  const double rms1 = cv::calibrateCamera(objects, lefts, size, K1, D1, rv, tv, cv::CALIB_FIX_K3);
  const double rms2 = cv::calibrateCamera(objects, rights, size, K2, D2, rv, tv, cv::CALIB_FIX_K3);
  const double rmsStereo = cv::stereoCalibrate(objects, lefts, rights, K1, D1, K2, D2, size, R, T, E, F, cv::CALIB_FIX_INTRINSIC);
  qInfo("calibration on %zu pairs: RMS left %.3f px, right %.3f px, stereo %.3f px; baseline %.1f mm", objects.size(), rms1, rms2,
        rmsStereo, cv::norm(T) * 1000);

  geometry::PinholeCamera left, right;
  left.K = toEigen(K1);
  right.K = toEigen(K2);
  left.width = right.width = size.width;
  left.height = right.height = size.height;
  // stereoCalibrate's (R, T) take left-camera coordinates to right-camera ones: with the left
  // camera as the world, that is the right camera's cam_from_world.
  Eigen::Isometry3d rightFromLeft = Eigen::Isometry3d::Identity();
  rightFromLeft.linear() = toEigen(R);
  rightFromLeft.translation() = Eigen::Vector3d(T.at<double>(0), T.at<double>(1), T.at<double>(2));
  right.world_from_cam = rightFromLeft.inverse();
  cameras_ = {left, right};

  left_ = undistorted(heldLeft, K1, D1);
  right_ = undistorted(heldRight, K2, D2);
  const hands::KeypointTriangulator triangulator(cameras_);
  for (int i = 0; i < kCorners; ++i) {
    const std::array<hands::Observation, 2> obs = {{{0, left_[size_t(i)]}, {1, right_[size_t(i)]}}};
    const auto p = triangulator.triangulate(obs);
    QVERIFY2(p.ok, qPrintable(QString("corner %1").arg(i)));
    board_.push_back(p.point);
  }
  cv::Mat pixels[2] = {cv::Mat(2, kCorners, CV_64F), cv::Mat(2, kCorners, CV_64F)}, P[2], X;
  for (int v = 0; v < 2; ++v) {
    const auto& px = v == 0 ? left_ : right_;
    for (int i = 0; i < kCorners; ++i)
      for (int k = 0; k < 2; ++k) pixels[v].at<double>(k, i) = px[size_t(i)][k];
    P[v].create(3, 4, CV_64F);
    const auto Pe = cameras_[size_t(v)].projectionMatrix();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) P[v].at<double>(r, c) = Pe(r, c);
  }
  cv::triangulatePoints(P[0], P[1], pixels[0], pixels[1], X);
  for (int i = 0; i < kCorners; ++i)
    dlt_.emplace_back(Eigen::Vector3d(X.at<double>(0, i), X.at<double>(1, i), X.at<double>(2, i)) / X.at<double>(3, i));
}

void TestTriangulationReal::heldOutBoardIsFlatWithItsSquareSize() {
  QCOMPARE(board_.size(), size_t(kCorners));
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : board_) mean += p;
  mean /= kCorners;
  Eigen::MatrixXd centred(kCorners, 3);
  for (int i = 0; i < kCorners; ++i) centred.row(i) = (board_[size_t(i)] - mean).transpose();
  // The least-squares plane's normal is the smallest singular direction; its singular value is
  // the root of the summed squared distances to that plane.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred);
  const double planeRms = svd.singularValues()(2) / std::sqrt(double(kCorners));

  double sumDev = 0, maxDev = 0;
  int pairs = 0;
  auto neighbour = [&](int a, int b) {
    const double dev = std::abs((board_[size_t(a)] - board_[size_t(b)]).norm() / kSquare - 1);
    sumDev += dev, maxDev = std::max(maxDev, dev), ++pairs;
  };
  for (int r = 0; r < kBoard.height; ++r)
    for (int c = 0; c < kBoard.width; ++c) {
      const int i = r * kBoard.width + c;
      if (c + 1 < kBoard.width) neighbour(i, i + 1);
      if (r + 1 < kBoard.height) neighbour(i, i + kBoard.width);
    }
  const double meanDev = sumDev / pairs;
  double fromDlt = 0;
  for (int i = 0; i < kCorners; ++i) fromDlt = std::max(fromDlt, (board_[size_t(i)] - dlt_[size_t(i)]).norm());
  qInfo("held-out pair %s at %.0f mm: plane RMS %.3f mm = %.2f%% of a square; %d neighbour distances off the square by "
        "%.2f%% on average, %.2f%% at most; at most %.4f mm from OpenCV's DLT",
        kHeldOut.c_str(), mean.norm() * 1000, planeRms * 1000, 100 * planeRms / kSquare, pairs, 100 * meanDev, 100 * maxDev,
        fromDlt * 1000);
  // 1% of a square, with little margin: this pair is at 0.96%, and holding out each of the 13
  // pairs in turn gives 1.0% on average, 0.89% median, 1.7% at worst; OpenCV's DLT from the same
  // pixels is as far from flat, so the figure is the calibration's and the corners' precision.
  // Judge a change to detection or calibration on all pairs, not on this one. A wrong pose or
  // intrinsic bends or scales the board by several percent.
  QVERIFY2(planeRms < 0.01 * kSquare, qPrintable(QString("plane RMS %1 mm").arg(planeRms * 1000)));
  QVERIFY2(meanDev < 0.02, qPrintable(QString("mean deviation %1%").arg(100 * meanDev)));
  // Two views with residuals of a tenth of a pixel: the reprojection optimum and the algebraic
  // one are micrometres apart; a triangulator reading a camera otherwise than its projection
  // matrix does (a rotation transposed, K's inverse misapplied) is millimetres off.
  QVERIFY2(fromDlt < 0.00005, qPrintable(QString("%1 mm from the DLT").arg(fromDlt * 1000)));
}

void TestTriangulationReal::aBadThirdViewDropsOut_data() {
  QTest::addColumn<bool>("reversed");
  // The detector's own failure: the board's corners in the opposite order, like a hand
  // detector swapping left and right; pixels that are geometrically consistent but wrong.
  QTest::newRow("corners in reverse order") << true;
  QTest::newRow("random pixels") << false;
}

void TestTriangulationReal::aBadThirdViewDropsOut() {
  QFETCH(bool, reversed);
  QCOMPARE(board_.size(), size_t(kCorners));
  // A third camera mirrored to the left camera's other side, looking the same way.
  geometry::PinholeCamera bad = cameras_[0];
  bad.world_from_cam.translation() = -cameras_[1].center();
  std::vector<Eigen::Vector2d> badPixels;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, bad.width), v(0, bad.height);
  for (int i = 0; i < kCorners; ++i) {
    if (reversed) {
      const auto p = bad.projectWorld(board_[size_t(kCorners - 1 - i)]);
      QVERIFY(p);
      badPixels.push_back(p->head<2>());
    } else {
      badPixels.emplace_back(u(rng), v(rng));
    }
  }
  const hands::KeypointTriangulator triangulator({cameras_[0], cameras_[1], bad});
  int wrong = 0;
  double worstShift = 0;
  for (int i = 0; i < kCorners; ++i) {
    const std::array<hands::Observation, 3> obs = {{{0, left_[size_t(i)]}, {2, badPixels[size_t(i)]}, {1, right_[size_t(i)]}}};
    const auto p = triangulator.triangulate(obs);
    if (!p.ok || p.views != std::vector<int>{0, 1}) {
      ++wrong;
      continue;
    }
    worstShift = std::max(worstShift, (p.point - board_[size_t(i)]).norm());
  }
  qInfo("%d of %d corners kept the bad view or failed; largest shift from the two-view point %.2e mm", wrong, kCorners,
        worstShift * 1000);
  QCOMPARE(wrong, 0);
  // The same inliers as without the bad view: the same point.
  QVERIFY2(worstShift < 1e-6, qPrintable(QString::number(worstShift)));
}

QTEST_GUILESS_MAIN(TestTriangulationReal)
#include "test_triangulation_real.moc"
