// ManoFitter on the stand-in hand (MANO's own files are licensed): the joints-only forward and
// the posed-vertex Jacobians agree with hands::forward(); pass (a) recovers random poses from
// noisy joints (warm and flat starts, missing joints, bad input); pass (b) with surface points
// beats pass (a) on the vertices; shape calibration recovers the betas.
#include <QtTest>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <random>

#include "hands/mano_fitter.h"
#include "hands/mano_joints.h"
#include "hands/mano_shape.h"
#include "hands/mano_surface.h"
#include "synth/standin_hand.h"

using namespace hocap;
using hands::Pose51;
using Betas = std::array<double, 10>;
using Targets = std::array<Eigen::Vector3d, 21>;
using Weights = std::array<double, 21>;

namespace {

Pose51 randomPose(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  Pose51 p;
  const Eigen::Vector3d axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
  p.head<3>() = std::uniform_real_distribution<double>(0, M_PI)(rng) * axis;
  for (int c = 0; c < 45; ++c) p[3 + c] = 0.4 * g(rng);
  p.tail<3>() = Eigen::Vector3d(0.1 * g(rng), 0.1 * g(rng), 0.6 + 0.1 * g(rng));
  return p;
}

Targets jointsOf(const hands::ManoOutput& out) {
  Targets t;
  for (int i = 0; i < 21; ++i) t[static_cast<std::size_t>(i)] = out.joints21.row(i).transpose();
  return t;
}

// Isotropic noise of the given RMS 3D length.
Targets noisy(Targets t, double rms, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, rms / std::sqrt(3.0));
  for (auto& x : t) x += Eigen::Vector3d(g(rng), g(rng), g(rng));
  return t;
}

double mpjpe(const hands::ManoModel& m, const Pose51& pose, const Betas& betas, const Targets& truth) {
  const auto out = hands::forward(m, pose, betas);
  double s = 0;
  for (int i = 0; i < 21; ++i) s += (out.joints21.row(i).transpose() - truth[static_cast<std::size_t>(i)]).norm();
  return s / 21;
}

double vertexError(const hands::ManoModel& m, const Pose51& pose, const Pose51& truth, const Betas& betas) {
  const auto a = hands::forward(m, pose, betas), b = hands::forward(m, truth, betas);
  return (a.vertices - b.vertices).rowwise().norm().mean();
}

// Area-weighted points on the posed mesh, with Gaussian noise along the face normal.
std::vector<Eigen::Vector3f> surfacePoints(const hands::ManoModel& m, const hands::ManoOutput& out, int n, double noise, std::mt19937_64& rng) {
  std::vector<double> cdf;
  double total = 0;
  auto corner = [&](int f, int k) -> Eigen::Vector3d { return out.vertices.row(m.faces(f, k)).transpose(); };
  for (int f = 0; f < m.faces.rows(); ++f) {
    total += 0.5 * (corner(f, 1) - corner(f, 0)).cross(corner(f, 2) - corner(f, 0)).norm();
    cdf.push_back(total);
  }
  std::uniform_real_distribution<double> uni(0, 1);
  std::normal_distribution<double> g(0, noise);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < n; ++i) {
    const int f = static_cast<int>(std::lower_bound(cdf.begin(), cdf.end(), uni(rng) * total) - cdf.begin());
    double u = uni(rng), v = uni(rng);
    if (u + v > 1) u = 1 - u, v = 1 - v;
    const Eigen::Vector3d a = corner(f, 0), b = corner(f, 1), c = corner(f, 2);
    const Eigen::Vector3d nrm = (b - a).cross(c - a).normalized();
    pts.push_back((a + u * (b - a) + v * (c - a) + g(rng) * nrm).cast<float>());
  }
  return pts;
}

Pose51 nearby(const Pose51& p, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  Pose51 q = p;
  for (int i = 0; i < 3; ++i) q[i] += 0.05 * g(rng);
  for (int c = 0; c < 45; ++c) q[3 + c] += 0.1 * g(rng);
  for (int i = 48; i < 51; ++i) q[i] += 0.005 * g(rng);
  return q;
}

Weights ones() {
  Weights w;
  w.fill(1.0);
  return w;
}

}  // namespace

class TestManoFitter : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void jointsOnlyForwardMatchesForward();
  void posedVerticesAndJacobianMatchForward();
  void keypointsRecoverPoseFromWarmStart();
  void keypointsRecoverPoseFromFlatStart();
  void missingJointsAreTolerated();
  void badInputGivesReasonNotCrash();
  void reprojectionTermPullsTowardsPixels();
  void surfacePassBeatsKeypointsOnVertices();
  void isolatesPointsNearTheHand();
  void shapeCalibrationRecoversBetas();

 private:
  hands::ManoModel model_;
  Betas betas_{0.3, -0.2, 0.5, 0.1, -0.4, 0.2, 0.0, 0.3, -0.1, 0.2};
};

void TestManoFitter::initTestCase() { model_ = synth::makeStandinHand(hands::HandSide::Right); }

void TestManoFitter::jointsOnlyForwardMatchesForward() {
  std::mt19937_64 rng(1);
  double worst = 0;
  for (int trial = 0; trial < 20; ++trial) {
    Pose51 pose = randomPose(rng);
    if (trial == 0) pose.head<3>().setZero();  // the first-order branch of the rotation
    const auto jm = hands::makeManoJointsModel(model_, betas_);
    double j[63];
    hands::manoJoints(jm, pose.data(), j);
    const auto ref = hands::forward(model_, pose, betas_);
    for (int i = 0; i < 21; ++i)
      for (int a = 0; a < 3; ++a) worst = std::max(worst, std::abs(j[3 * i + a] - ref.joints21(i, a)));
  }
  qInfo("joints-only forward vs forward(): max difference %.3g m", worst);
  QVERIFY(worst < 1e-9);
}

void TestManoFitter::posedVerticesAndJacobianMatchForward() {
  std::mt19937_64 rng(2);
  const hands::ManoSurfaceModel surface(model_);
  const auto shaped = hands::shapeMano(model_, betas_);
  const Pose51 pose = randomPose(rng);
  std::vector<int> ids;
  for (int v = 0; v < hands::kManoVertices; v += 7) ids.push_back(v);
  ids.push_back(745);
  hands::RowMatrixX3<double> values;
  hands::PoseJacobian J;
  hands::posedVertices(surface, shaped, pose.data(), ids, values, &J);
  const auto ref = hands::forward(model_, pose, betas_);
  double worstValue = 0;
  for (std::size_t i = 0; i < ids.size(); ++i)
    worstValue = std::max(worstValue, (values.row(static_cast<Eigen::Index>(i)) - ref.vertices.row(ids[i])).norm());
  QVERIFY2(worstValue < 1e-9, qPrintable(QString::number(worstValue)));
  // Central differences of forward() for every parameter.
  double worstJac = 0, scale = 0;
  const double h = 1e-6;
  for (int k = 0; k < 51; ++k) {
    Pose51 a = pose, b = pose;
    a[k] += h;
    b[k] -= h;
    const auto fa = hands::forward(model_, a, betas_), fb = hands::forward(model_, b, betas_);
    for (std::size_t i = 0; i < ids.size(); ++i)
      for (int ax = 0; ax < 3; ++ax) {
        const double fd = (fa.vertices(ids[i], ax) - fb.vertices(ids[i], ax)) / (2 * h);
        worstJac = std::max(worstJac, std::abs(fd - J(3 * static_cast<Eigen::Index>(i) + ax, k)));
        scale = std::max(scale, std::abs(fd));
      }
  }
  qInfo("posed vertices: value %.3g m, Jacobian %.3g (largest entry %.3g)", worstValue, worstJac, scale);
  QVERIFY(worstJac < 1e-6 * std::max(1.0, scale));
  // The joints (the keypoint pass's analytic forward) likewise.
  hands::RowMatrixX3<double> joints;
  hands::PoseJacobian dJ;
  hands::posedJoints(surface, shaped, pose.data(), joints, &dJ);
  QVERIFY((joints - ref.joints21).cwiseAbs().maxCoeff() < 1e-9);
  double worstJoint = 0;
  for (int k = 0; k < 51; ++k) {
    Pose51 a = pose, b = pose;
    a[k] += h;
    b[k] -= h;
    const hands::RowMatrixX3<double> fd = (hands::forward(model_, a, betas_).joints21 - hands::forward(model_, b, betas_).joints21) / (2 * h);
    for (int i = 0; i < 21; ++i)
      for (int ax = 0; ax < 3; ++ax) worstJoint = std::max(worstJoint, std::abs(fd(i, ax) - dJ(3 * i + ax, k)));
  }
  qInfo("posed joints: Jacobian %.3g", worstJoint);
  QVERIFY(worstJoint < 1e-6);
}

void TestManoFitter::keypointsRecoverPoseFromWarmStart() {
  std::mt19937_64 rng(3);
  const hands::ManoFitter fitter(model_);
  double sum = 0, worst = 0, seconds = 0;
  int iterations = 0;
  const int trials = 30;
  for (int trial = 0; trial < trials; ++trial) {
    const Pose51 truth = randomPose(rng);
    const Targets exact = jointsOf(hands::forward(model_, truth, betas_));
    const Targets targets = noisy(exact, 0.002, rng);
    const Pose51 previous = nearby(truth, rng);
    const auto t = std::chrono::steady_clock::now();
    const auto r = fitter.fitKeypoints(targets, ones(), previous, betas_, previous);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    QVERIFY2(r.ok, r.reason.c_str());
    const double e = mpjpe(model_, r.pose51, betas_, exact);
    sum += e;
    worst = std::max(worst, e);
    iterations += r.iterations;
  }
  qInfo("warm start, 2 mm noise: MPJPE mean %.2f mm, worst %.2f mm; %.0f fits/s, %.1f iterations", 1000 * sum / trials, 1000 * worst,
        trials / seconds, double(iterations) / trials);
  QVERIFY(sum / trials < 0.005);
  QVERIFY(worst < 0.006);
}

void TestManoFitter::keypointsRecoverPoseFromFlatStart() {
  std::mt19937_64 rng(4);
  const hands::ManoFitter fitter(model_);
  std::normal_distribution<double> g(0, 0.02);
  std::vector<double> errors;
  for (int trial = 0; trial < 20; ++trial) {
    const Pose51 truth = randomPose(rng);
    const Targets exact = jointsOf(hands::forward(model_, truth, betas_));
    Pose51 start = Pose51::Zero();  // flat hand, no rotation, translation 2 cm off per axis
    start.tail<3>() = truth.tail<3>() + Eigen::Vector3d(g(rng), g(rng), g(rng));
    const auto r = fitter.fitKeypoints(noisy(exact, 0.002, rng), ones(), start, betas_);
    QVERIFY2(r.ok, r.reason.c_str());
    errors.push_back(mpjpe(model_, r.pose51, betas_, exact));
  }
  std::sort(errors.begin(), errors.end());
  double mean = 0;
  for (double e : errors) mean += e / static_cast<double>(errors.size());
  qInfo("flat start: MPJPE mean %.2f mm, median %.2f mm, worst %.2f mm", 1000 * mean, 1000 * errors[errors.size() / 2], 1000 * errors.back());
  QVERIFY(errors[errors.size() / 2] < 0.005);
  QVERIFY(errors[errors.size() * 9 / 10 - 1] < 0.005);  // 90% of the fits
}

void TestManoFitter::missingJointsAreTolerated() {
  std::mt19937_64 rng(5);
  const hands::ManoFitter fitter(model_);
  const Pose51 truth = randomPose(rng);
  const Targets exact = jointsOf(hands::forward(model_, truth, betas_));
  Targets targets = noisy(exact, 0.002, rng);
  Weights w = ones();
  for (int j : {4, 8, 15, 19}) {  // a thumb tip, an index tip, a ring dip, a little pip
    w[static_cast<std::size_t>(j)] = 0;
    targets[static_cast<std::size_t>(j)].setConstant(std::nan(""));
  }
  const auto r = fitter.fitKeypoints(targets, w, nearby(truth, rng), betas_);
  QVERIFY2(r.ok, r.reason.c_str());
  QVERIFY(r.pose51.allFinite());
  const double e = mpjpe(model_, r.pose51, betas_, exact);
  qInfo("4 joints missing: MPJPE over all 21 %.2f mm, fit error over the given %.2f mm", 1000 * e, 1000 * r.mean_joint_error_m);
  QVERIFY(r.mean_joint_error_m < 0.005);
  QVERIFY(e < 0.01);
}

void TestManoFitter::badInputGivesReasonNotCrash() {
  std::mt19937_64 rng(6);
  const hands::ManoFitter fitter(model_);
  const Pose51 truth = randomPose(rng);
  Targets targets = jointsOf(hands::forward(model_, truth, betas_));
  Targets nanTargets = targets;
  nanTargets[7].x() = std::nan("");
  auto r = fitter.fitKeypoints(nanTargets, ones(), truth, betas_);
  QVERIFY(!r.ok);
  QVERIFY(r.reason.find("joint 7") != std::string::npos);
  r = fitter.fitWithSurface(nanTargets, ones(), {Eigen::Vector3f(0, 0, 0.6f)}, truth, betas_);
  QVERIFY(!r.ok);
  QVERIFY(!r.reason.empty());
  Pose51 nanStart = truth;
  nanStart[20] = std::numeric_limits<double>::infinity();
  r = fitter.fitKeypoints(targets, ones(), nanStart, betas_);
  QVERIFY(!r.ok);
  QVERIFY(r.reason.find("start") != std::string::npos);
  Weights few{};
  few[0] = few[5] = 1;
  r = fitter.fitKeypoints(targets, few, truth, betas_);
  QVERIFY(!r.ok);
  QVERIFY(r.reason.find("only 2 joints") != std::string::npos);
  // NaN hand points are skipped, not fitted.
  std::vector<Eigen::Vector3f> points = {Eigen::Vector3f::Constant(std::nanf(""))};
  r = fitter.fitWithSurface(targets, ones(), points, truth, betas_);
  QVERIFY2(r.ok, r.reason.c_str());
}

void TestManoFitter::reprojectionTermPullsTowardsPixels() {
  // Only 2D keypoints pin the index tip (its 3D target is missing): with the term on, the
  // fitted tip lands nearer the true one than with the term off.
  std::mt19937_64 rng(7);
  const Pose51 truth = randomPose(rng);
  const auto exactOut = hands::forward(model_, truth, betas_);
  const Targets exact = jointsOf(exactOut);
  Weights w = ones();
  w[8] = 0;
  std::vector<hands::JointObservation2D> obs;
  for (int c = 0; c < 3; ++c) {
    geometry::PinholeCamera cam;
    cam.K << 600, 0, 320, 0, 600, 240, 0, 0, 1;
    const Eigen::Vector3d centre = exact[0] + Eigen::Vector3d(0.3 * std::cos(2.1 * c), 0.3 * std::sin(2.1 * c), -0.5);
    const Eigen::Vector3d z = (exact[0] - centre).normalized();
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitY()).normalized();
    cam.world_from_cam.linear() << x, z.cross(x), z;
    cam.world_from_cam.translation() = centre;
    cam.width = 640;
    cam.height = 480;
    const auto px = cam.projectWorld(exact[8]);
    QVERIFY(px.has_value());
    obs.push_back({cam, 8, px->head<2>(), 1.0});
  }
  const Pose51 start = nearby(truth, rng);
  hands::FitParams on;
  on.reprojection = 1.0;
  const auto withPx = hands::ManoFitter(model_, on).fitKeypoints(exact, w, start, betas_, {}, obs);
  hands::FitParams off;
  off.reprojection = 0;
  const auto without = hands::ManoFitter(model_, off).fitKeypoints(exact, w, start, betas_, {}, obs);
  QVERIFY(withPx.ok && without.ok);
  const auto tip = [&](const Pose51& p) { return (hands::forward(model_, p, betas_).joints21.row(8).transpose() - exact[8]).norm(); };
  qInfo("index tip missing in 3D: error %.2f mm with 3 views' pixels, %.2f mm without", 1000 * tip(withPx.pose51), 1000 * tip(without.pose51));
  QVERIFY(tip(withPx.pose51) < 0.002);
  QVERIFY(tip(withPx.pose51) < tip(without.pose51));
}

void TestManoFitter::surfacePassBeatsKeypointsOnVertices() {
  std::mt19937_64 rng(8);
  const hands::ManoFitter fitter(model_);
  double sumA = 0, sumB = 0, secondsB = 0;
  const int trials = 8;
  int better = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const Pose51 truth = randomPose(rng);
    const auto out = hands::forward(model_, truth, betas_);
    const Targets targets = noisy(jointsOf(out), 0.006, rng);  // rough triangulated keypoints
    const auto points = surfacePoints(model_, out, 2000, 0.001, rng);
    const auto a = fitter.fitKeypoints(targets, ones(), nearby(truth, rng), betas_);
    QVERIFY2(a.ok, a.reason.c_str());
    const auto t = std::chrono::steady_clock::now();
    const auto b = fitter.fitWithSurface(targets, ones(), points, a.pose51, betas_);
    secondsB += std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    QVERIFY2(b.ok, b.reason.c_str());
    const double ea = vertexError(model_, a.pose51, truth, betas_), eb = vertexError(model_, b.pose51, truth, betas_);
    sumA += ea;
    sumB += eb;
    better += eb < ea;
    QVERIFY(b.surface_points > 1500);
    QVERIFY(b.rms_surface_m < 0.003);
  }
  qInfo("vertex error: keypoints %.2f mm, + surface %.2f mm (better in %d of %d); surface pass %.1f fits/s", 1000 * sumA / trials,
        1000 * sumB / trials, better, trials, trials / secondsB);
  QVERIFY(sumB < 0.7 * sumA);
  QCOMPARE(better, trials);
}

void TestManoFitter::isolatesPointsNearTheHand() {
  std::mt19937_64 rng(9);
  const Pose51 pose = randomPose(rng);
  const auto out = hands::forward(model_, pose, betas_);
  auto cloud = surfacePoints(model_, out, 500, 0.002, rng);
  const std::size_t near = cloud.size();
  const Eigen::Vector3f far = out.vertices.colwise().mean().transpose().cast<float>() + Eigen::Vector3f(0.3f, 0, 0);
  for (int i = 0; i < 100; ++i) cloud.push_back(far + Eigen::Vector3f::Random() * 0.05f);
  const auto kept = hands::isolateHandPoints(cloud, out, 0.01, &model_.faces);
  QCOMPARE(kept.size(), near);
  // Nearest vertex as the surface: the far points still go, nearly all near ones stay.
  const auto byVertex = hands::isolateHandPoints(cloud, out, 0.01);
  QVERIFY(byVertex.size() <= near);
  QVERIFY(byVertex.size() >= near * 95 / 100);
}

void TestManoFitter::shapeCalibrationRecoversBetas() {
  std::mt19937_64 rng(10);
  const Betas truth{1.0, -0.8, 0.6, 1.2, -0.5, 0.9, -1.1, 0.7, 0.5, -1.3};
  std::vector<hands::ShapeFrame> frames;
  for (int f = 0; f < 6; ++f) {
    const Pose51 pose = randomPose(rng);
    const auto out = hands::forward(model_, pose, truth);
    hands::ShapeFrame frame;
    frame.targets = noisy(jointsOf(out), 0.001, rng);
    frame.weights = ones();
    frame.handPoints = surfacePoints(model_, out, 2000, 0.0005, rng);
    frame.startPose = nearby(pose, rng);
    frames.push_back(std::move(frame));
  }
  const auto t = std::chrono::steady_clock::now();
  const auto r = hands::calibrateShape(model_, frames, 8);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  QVERIFY2(r.ok, r.reason.c_str());
  const Eigen::Map<const Eigen::Matrix<double, 10, 1>> b(r.betas.data()), bt(truth.data());
  const double rel = (b - bt).norm() / bt.norm();
  QString text;
  for (double x : r.betas) text += QString::number(x, 'f', 3) + " ";
  qInfo("betas %s; relative error %.3f; %.1f s", qPrintable(text), rel, s);
  QVERIFY(rel < 0.1);  // the bar
  for (double e : r.joint_error_m) QVERIFY(e < 0.003);
}

QTEST_GUILESS_MAIN(TestManoFitter)
#include "test_mano_fitter.moc"
