// The stand-in hand has MANO's structure: one surface open at the wrist exactly where HO-Cap's
// 14 faces close it, fingertips at MANO's ids, weights that sum to one; its pickle loads in
// numpy/scipy as a MANO file does and through our MANO loader with identical arrays.
#include <Eigen/Geometry>
#include <QtTest>
#include <map>

#include "hands/mano_forward.h"
#include "hands/mano_model.h"
#include "synth/standin_hand.h"
#include "test_support.h"

using namespace hocap;

class TestStandinHand : public QObject {
  Q_OBJECT
 private slots:
  void closedOrientedSurface_data();
  void closedOrientedSurface();
  void pickleLoadsInNumpyAndOurLoader();
  void graspCurlsFingersTowardPalm();
};

void TestStandinHand::closedOrientedSurface_data() {
  QTest::addColumn<int>("side");
  QTest::newRow("right") << int(hands::HandSide::Right);
  QTest::newRow("left") << int(hands::HandSide::Left);
}

void TestStandinHand::closedOrientedSurface() {
  QFETCH(int, side);
  const auto m = synth::makeStandinHand(static_cast<hands::HandSide>(side));
  QCOMPARE(m.vTemplate.rows(), Eigen::Index{778});
  QCOMPARE(m.faces.rows(), Eigen::Index{1552});
  // Every directed edge once, and its reverse once: closed and consistently oriented.
  std::map<std::pair<int, int>, int> directed;
  for (Eigen::Index i = 0; i < m.faces.rows(); ++i)
    for (int k = 0; k < 3; ++k) ++directed[{m.faces(i, k), m.faces(i, (k + 1) % 3)}];
  for (const auto& [e, n] : directed) {
    QVERIFY2(n == 1, qPrintable(QString("edge %1-%2 used %3 times").arg(e.first).arg(e.second).arg(n)));
    QVERIFY2(directed.count({e.second, e.first}) == 1, qPrintable(QString("edge %1-%2 has no twin").arg(e.first).arg(e.second)));
  }
  double volume = 0;
  for (Eigen::Index i = 0; i < m.faces.rows(); ++i) {
    const Eigen::Vector3d a = m.vTemplate.row(m.faces(i, 0)), b = m.vTemplate.row(m.faces(i, 1)), c = m.vTemplate.row(m.faces(i, 2));
    volume += a.dot(b.cross(c)) / 6;
  }
  QVERIFY2(volume > 50e-6 && volume < 600e-6, qPrintable(QString::number(volume)));  // a hand: ~ 50 to 600 ml
  for (Eigen::Index v = 0; v < 778; ++v) QVERIFY(std::abs(m.weights.row(v).sum() - 1) < 1e-12);
  // Each fingertip vertex is the farthest point of its finger from the wrist.
  const auto tips = hands::manoFingertipVertices(m.side);
  const Eigen::Vector3d wrist = (m.jRegressor * m.vTemplate).row(0);
  for (int t = 1; t < 5; ++t) QVERIFY((Eigen::Vector3d(m.vTemplate.row(tips[static_cast<std::size_t>(t)])) - wrist).norm() > 0.12);
}

void TestStandinHand::pickleLoadsInNumpyAndOurLoader() {
  test::TempDir dir("standin");
  const auto m = synth::makeStandinHand(hands::HandSide::Right);
  const auto path = dir.path() / "MANO_RIGHT.pkl";
  synth::writeManoPickle(path, m);
  const auto r = test::runPython(R"(
import sys, pickle, numpy as np, scipy.sparse
d = pickle.load(open(sys.argv[1], 'rb'), encoding='latin1')
assert d['v_template'].shape == (778, 3) and d['shapedirs'].shape == (778, 3, 10) and d['posedirs'].shape == (778, 3, 135)
assert scipy.sparse.issparse(d['J_regressor']) and d['J_regressor'].shape == (16, 778), type(d['J_regressor'])
assert d['weights'].shape == (778, 16) and d['f'].shape == (1538, 3) and d['f'].dtype == np.uint32
assert d['kintree_table'].shape == (2, 16) and d['kintree_table'][0, 0] == 4294967295
assert d['hands_components'].shape == (45, 45) and d['hands_mean'].shape == (45,)
assert d['bs_type'] == 'lrotmin' and d['bs_style'] == 'lbs'
assert np.allclose(d['hands_components'] @ d['hands_components'].T, np.eye(45))
J = d['J_regressor'] @ d['v_template']
assert np.allclose(J, d['J']), 'J'
print('ok'))", {QString::fromStdString(path.string())});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
  const auto back = hands::loadManoModel(path, hands::HandSide::Right);
  QVERIFY(back.vTemplate == m.vTemplate);
  QVERIFY(back.shapeDirs == m.shapeDirs);
  QVERIFY(back.poseDirs == m.poseDirs);
  QVERIFY(back.weights == m.weights);
  QVERIFY(back.faces == m.faces);
  QVERIFY((back.jRegressor - m.jRegressor).cwiseAbs().maxCoeff() == 0);
  QVERIFY(back.handsComponents == m.handsComponents);
  QVERIFY(back.parents == m.parents);
}

void TestStandinHand::graspCurlsFingersTowardPalm() {
  const auto m = synth::makeStandinHand(hands::HandSide::Right);
  const std::array<double, 10> betas{};
  Eigen::Matrix<double, 51, 1> open = Eigen::Matrix<double, 51, 1>::Zero(), fist = open;
  open.segment<45>(3) = synth::graspCoefficients(m, 0.0, 0.0, 0.0);
  fist.segment<45>(3) = synth::graspCoefficients(m, 1.0, 0.0, 1.0);
  const auto a = hands::forward(m, open, betas), b = hands::forward(m, fist, betas);
  // Index tip (MediaPipe joint 8): flat it points along +x; curled it moves down (-y) and back.
  QVERIFY2(std::abs(a.joints21(8, 1)) < 0.01, qPrintable(QString("%1 %2 %3").arg(a.joints21(8, 0)).arg(a.joints21(8, 1)).arg(a.joints21(8, 2))));
  QVERIFY(b.joints21(8, 1) < a.joints21(8, 1) - 0.03);
  QVERIFY(b.joints21(8, 0) < a.joints21(8, 0) - 0.03);
  // The wrist does not move with the fingers.
  QVERIFY((a.joints21.row(0) - b.joints21.row(0)).norm() < 1e-12);
}

QTEST_GUILESS_MAIN(TestStandinHand)
#include "test_standin_hand.moc"
