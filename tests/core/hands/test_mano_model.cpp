// MANO model: a pickle in the layout of MANO_RIGHT.pkl (written by make_mano_fixture.py the way
// Python 2 wrote the real one) loads key by key, and the forward pass agrees with analytic
// cases and with an independent numpy implementation of HO-Cap's manopth settings.
#include <QtTest>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <ceres/jet.h>
#include <cmath>
#include <memory>

#include "hands/mano_forward.h"
#include "hands/mano_model.h"
#include "io/format_error.h"
#include "io/npy.h"
#include "test_support.h"

using namespace hocap;
using hands::HandSide;
using Pose = Eigen::Matrix<double, 51, 1>;

class TestManoModel : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void loadsEveryKeyOfTheLayout();
  void zeroPoseGivesRegressedRestJoints();
  void globalRotationTurnsAboutTheWrist();
  void translationPutsTheWristAtJ0PlusT();
  void fingerJointMovesOnlyItsSubtree();
  void matchesIndependentNumpyForwardPass();
  void jetForwardMatchesDoubleAndFiniteDifferences();
  void wrongLayoutNamesFileAndKey();

 private:
  std::filesystem::path file(const std::string& name) const { return dir_->path() / name; }
  Eigen::MatrixXd ref(const std::string& name) const;
  std::array<double, 10> refBetas() const;

  std::unique_ptr<test::TempDir> dir_;
  hands::ManoModel right_, flat_;
};

Eigen::MatrixXd TestManoModel::ref(const std::string& name) const {
  const auto a = io::readNpy(file("ref_" + name + ".npy"));
  const auto v = a.asDoubles();
  const auto rows = static_cast<Eigen::Index>(a.shape.empty() ? 1 : a.shape[0]);
  const auto cols = static_cast<Eigen::Index>(v.size()) / std::max<Eigen::Index>(rows, 1);
  return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(v.data(), rows, cols);
}

std::array<double, 10> TestManoModel::refBetas() const {
  const auto b = ref("betas");
  std::array<double, 10> out{};
  for (int i = 0; i < 10; ++i) out[static_cast<std::size_t>(i)] = b(i, 0);
  return out;
}

void TestManoModel::initTestCase() {
  dir_ = std::make_unique<test::TempDir>("mano-model");
  const auto r = test::runPython(QString::fromStdString(test::readText(HOCAP_MANO_FIXTURE_SCRIPT)),
                                 {QString::fromStdString(dir_->path().string())});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  right_ = hands::loadManoModel(file("MANO_RIGHT.pkl"), HandSide::Right);
  flat_ = hands::loadManoModel(file("mano_flat.pkl"), HandSide::Right);
}

void TestManoModel::loadsEveryKeyOfTheLayout() {
  const auto& m = right_;
  QVERIFY(m.vTemplate == ref("v_template"));                        // inside a chumpy Ch
  QVERIFY(m.shapeDirs == ref("shapedirs").reshaped<Eigen::RowMajor>(2334, 10));
  QVERIFY(m.poseDirs == ref("posedirs").reshaped<Eigen::RowMajor>(2334, 135));  // Fortran in the file
  QVERIFY(m.jRegressor == ref("jreg"));                             // csc_matrix made dense
  QVERIFY(m.weights == ref("weights"));
  QVERIFY(m.handsComponents == ref("hands_components"));
  QVERIFY(m.handsMean == ref("hands_mean"));
  QVERIFY(flat_.handsMean.isZero(0));
  const std::array<int, 16> parents = {-1, 0, 1, 2, 0, 4, 5, 0, 7, 8, 0, 10, 11, 0, 13, 14};
  QVERIFY(m.parents == parents);  // root's 4294967295 read as no parent

  QCOMPARE(m.faces.rows(), Eigen::Index{1552});
  const Eigen::MatrixXd faces = ref("faces");
  QVERIFY(m.faces.topRows(1538).cast<double>() == faces);
  // HO-Cap's wrist faces: first, middle and last of the right hand's list.
  QVERIFY((m.faces.row(1538).array() == Eigen::Array3i(92, 38, 234).transpose()).all());
  QVERIFY((m.faces.row(1544).array() == Eigen::Array3i(118, 117, 215).transpose()).all());
  QVERIFY((m.faces.row(1551).array() == Eigen::Array3i(78, 108, 79).transpose()).all());
  const auto left = hands::loadManoModel(file("MANO_RIGHT.pkl"), HandSide::Left);
  QVERIFY(left.faces.topRows(1538) == m.faces.topRows(1538));
  for (int i = 1538; i < 1552; ++i) {
    // Same triangle, opposite winding: the left hand is a mirror image.
    QCOMPARE(left.faces(i, 0), m.faces(i, 0));
    QCOMPARE(left.faces(i, 1), m.faces(i, 2));
    QCOMPARE(left.faces(i, 2), m.faces(i, 1));
  }
  QCOMPARE(hands::manoFingertipVertices(HandSide::Left)[2], 445);
  QCOMPARE(hands::manoFingertipVertices(HandSide::Right)[2], 444);
}

// Zero pose with hands_mean = 0: every rotation is I, so the mesh is the shaped template and
// the joints are J_regressor * (v_template + shapedirs * beta).
void TestManoModel::zeroPoseGivesRegressedRestJoints() {
  const auto betas = refBetas();
  const auto out = hands::forward(flat_, Pose::Zero(), betas);
  const Eigen::Map<const Eigen::Matrix<double, 10, 1>> b(betas.data());
  const Eigen::MatrixXd shaped = (ref("v_template").reshaped<Eigen::RowMajor>(2334, 1) +
                                  ref("shapedirs").reshaped<Eigen::RowMajor>(2334, 10) * b).reshaped<Eigen::RowMajor>(778, 3);
  QVERIFY((out.vertices - shaped).cwiseAbs().maxCoeff() < 1e-12);
  QVERIFY((out.joints16 - ref("rest_joints")).cwiseAbs().maxCoeff() < 1e-12);
  QVERIFY((out.joints16 - ref("jreg") * shaped).cwiseAbs().maxCoeff() < 1e-12);
  // With the real (non-zero) hands_mean the same zero pose is the mean hand, not flat.
  QVERIFY((hands::forward(right_, Pose::Zero(), betas).vertices - shaped).cwiseAbs().maxCoeff() > 1e-4);
}

// A global axis-angle (0, 0, pi/2) turns every vertex by 90 degrees about z around J0.
void TestManoModel::globalRotationTurnsAboutTheWrist() {
  const auto betas = refBetas();
  const auto rest = hands::forward(flat_, Pose::Zero(), betas);
  Pose p = Pose::Zero();
  p[2] = M_PI / 2;
  const auto turned = hands::forward(flat_, p, betas);
  const Eigen::RowVector3d j0 = rest.joints16.row(0);
  for (Eigen::Index v = 0; v < 778; ++v) {
    const Eigen::RowVector3d d = rest.vertices.row(v) - j0;
    const Eigen::RowVector3d expected = j0 + Eigen::RowVector3d(-d.y(), d.x(), d.z());
    QVERIFY2((turned.vertices.row(v) - expected).norm() < 1e-12, qPrintable(QString::number(v)));
  }
  QVERIFY((turned.joints16.row(0) - j0).norm() < 1e-12);
}

// The translation is added last: the wrist lands on J0(beta) + t and the mesh moves by t.
void TestManoModel::translationPutsTheWristAtJ0PlusT() {
  const auto betas = refBetas();
  Pose p = ref("pose").reshaped(51, 1);
  p.tail<3>().setZero();
  const auto at0 = hands::forward(right_, p, betas);
  const Eigen::Vector3d t(0.3, -0.12, 0.75);
  p.tail<3>() = t;
  const auto moved = hands::forward(right_, p, betas);
  const Eigen::RowVector3d j0 = ref("rest_joints").row(0);
  QVERIFY((moved.joints16.row(0) - (j0 + t.transpose())).norm() < 1e-12);
  QVERIFY((moved.joints21.row(0) - (j0 + t.transpose())).norm() < 1e-12);
  QVERIFY(((moved.vertices - at0.vertices).rowwise() - t.transpose()).cwiseAbs().maxCoeff() < 1e-12);
}

// Bending joint 4 (middle finger, first joint) alone: PCA coefficients chosen so the finger
// pose is 0.6 rad about z there and zero elsewhere. Only vertices skinned to joints 4, 5, 6 move.
void TestManoModel::fingerJointMovesOnlyItsSubtree() {
  const auto betas = refBetas();
  Eigen::VectorXd finger = Eigen::VectorXd::Zero(45);
  finger[3 * (4 - 1) + 2] = 0.6;
  // finger pose = coeffs . hands_components  =>  hands_components^T coeffs = finger pose
  const Eigen::VectorXd coeffs = flat_.handsComponents.transpose().fullPivLu().solve(finger);
  Pose p = Pose::Zero();
  p.segment<45>(3) = coeffs;
  const auto rest = hands::forward(flat_, Pose::Zero(), betas);
  const auto bent = hands::forward(flat_, p, betas);
  int moved = 0, still = 0;
  for (Eigen::Index v = 0; v < 778; ++v) {
    const double w = flat_.weights(v, 4) + flat_.weights(v, 5) + flat_.weights(v, 6);
    const double d = (bent.vertices.row(v) - rest.vertices.row(v)).norm();
    if (w == 0) {
      QVERIFY2(d < 1e-12, qPrintable(QStringLiteral("vertex %1 moved by %2").arg(v).arg(d)));
      ++still;
    } else {
      QVERIFY2(d > 1e-7, qPrintable(QStringLiteral("vertex %1 (weight %2) did not move").arg(v).arg(w)));
      ++moved;
    }
  }
  QVERIFY(moved > 100 && still > 500);
  for (int j = 0; j < 16; ++j) {
    const double d = (bent.joints16.row(j) - rest.joints16.row(j)).norm();
    if (j == 5 || j == 6) QVERIFY2(d > 1e-4, qPrintable(QString::number(j)));
    else QVERIFY2(d < 1e-12, qPrintable(QString::number(j)));  // joint 4 turns about itself
  }
}

// The whole pass (PCA + hands_mean, Rodrigues, lrotmin blend shapes, LBS, tips, reorder) for a
// random pose and shape, both sides, against the numpy implementation in the fixture script.
void TestManoModel::matchesIndependentNumpyForwardPass() {
  const Pose p = ref("pose").reshaped(51, 1);
  const auto out = hands::forward(right_, p, refBetas());
  QCOMPARE(out.vertices.rows(), Eigen::Index{778});
  QCOMPARE(out.joints21.rows(), Eigen::Index{21});
  const double dv = (out.vertices - ref("verts")).cwiseAbs().maxCoeff();
  const double dj = (out.joints16 - ref("joints16")).cwiseAbs().maxCoeff();
  const double dr = (out.joints21 - ref("joints21_right")).cwiseAbs().maxCoeff();
  QVERIFY2(dv < 1e-9 && dj < 1e-9 && dr < 1e-9, qPrintable(QStringLiteral("%1 %2 %3").arg(dv).arg(dj).arg(dr)));
  QVERIFY((out.vertices - Eigen::MatrixXd(ref("v_template"))).cwiseAbs().maxCoeff() > 1e-2);  // really posed

  const auto left = hands::loadManoModel(file("MANO_RIGHT.pkl"), HandSide::Left);
  const auto outL = hands::forward(left, p, refBetas());
  QVERIFY((outL.joints21 - ref("joints21_left")).cwiseAbs().maxCoeff() < 1e-9);
  QVERIFY((outL.joints21.row(12) - outL.vertices.row(445)).norm() == 0);  // middle tip
}

// The templated pass runs on ceres::Jet: same values, derivatives as central differences.
void TestManoModel::jetForwardMatchesDoubleAndFiniteDifferences() {
  using Jet = ceres::Jet<double, 4>;
  const Pose p = ref("pose").reshaped(51, 1);
  const auto betas = refBetas();
  const int poseIndex[3] = {1, 7, 49};  // global rotation, a PCA coefficient, translation
  std::array<Jet, 51> pj;
  std::array<Jet, 10> bj;
  for (int i = 0; i < 51; ++i) pj[static_cast<std::size_t>(i)] = Jet(p[i]);
  for (int i = 0; i < 10; ++i) bj[static_cast<std::size_t>(i)] = Jet(betas[static_cast<std::size_t>(i)]);
  for (int k = 0; k < 3; ++k) pj[static_cast<std::size_t>(poseIndex[k])].v[k] = 1;
  bj[3].v[3] = 1;
  const auto jet = hands::manoForward<Jet>(right_, pj.data(), bj.data());
  const auto plain = hands::forward(right_, p, betas);

  const double h = 1e-6;
  for (int k = 0; k < 4; ++k) {
    Pose pp = p, pm = p;
    auto bp = betas, bm = betas;
    if (k < 3) {
      pp[poseIndex[k]] += h;
      pm[poseIndex[k]] -= h;
    } else {
      bp[3] += h;
      bm[3] -= h;
    }
    const Eigen::MatrixXd fd = (hands::forward(right_, pp, bp).vertices - hands::forward(right_, pm, bm).vertices) / (2 * h);
    double worst = 0;
    for (Eigen::Index v = 0; v < 778; ++v)
      for (int c = 0; c < 3; ++c) {
        QVERIFY(std::abs(jet.vertices(v, c).a - plain.vertices(v, c)) < 1e-12);
        worst = std::max(worst, std::abs(jet.vertices(v, c).v[k] - fd(v, c)));
      }
    QVERIFY2(worst < 1e-6, qPrintable(QStringLiteral("parameter %1: %2").arg(k).arg(worst)));
  }
}

// Pickles of another layout: the message names the file and the key (or what is wrong).
void TestManoModel::wrongLayoutNamesFileAndKey() {
  const std::vector<std::pair<std::string, QStringList>> cases = {
      {"missing_posedirs.pkl", {"'posedirs'", "not a MANO model"}},
      {"short_shapedirs.pkl", {"'shapedirs'", "(778, 3, 9)", "(778, 3, 10)"}},
      {"narrow_jregressor.pkl", {"'J_regressor'", "(16, 777)"}},
      {"huge_jregressor.pkl", {"'J_regressor'", "(68719476736, 778)", "(16, 778)"}},
      {"wrong_bs_type.pkl", {"'bs_type'", "maximum", "lrotmin"}},
      {"a_list.pkl", {"a list", "expected a dict"}},
      {"cyclic_kintree.pkl", {"'kintree_table'", "column 1"}},
      {"truncated.pkl", {"truncated"}},
  };
  for (const auto& [name, needles] : cases) {
    try {
      hands::loadManoModel(file("bad") / name, HandSide::Right);
      QFAIL(qPrintable(QString::fromStdString(name) + " was accepted"));
    } catch (const io::FormatError& e) {
      const QString what = e.what();
      QVERIFY2(what.contains(QString::fromStdString(name)), qPrintable(what));
      for (const auto& n : needles) QVERIFY2(what.contains(n), qPrintable(what));
    }
  }
}

QTEST_GUILESS_MAIN(TestManoModel)
#include "test_mano_model.moc"
