// The grid samplers on hand-filled grids: Jets give the double value and the analytic
// derivative, the gradient matches central differences, values grow outside the box, and
// Catmull-Rom reproduces linear fields and is C1 across cells.
#include <QtTest>

#include <ceres/jet.h>

#include <random>

#include "sdf/sdf_grid.h"

using namespace hocap;
using Jet = ceres::Jet<double, 3>;

namespace {

// A smooth, non-polynomial field on an 11 x 9 x 7 grid with 1 cm nodes.
sdf::SdfGrid wavyGrid() {
  sdf::SdfGrid g;
  g.origin = {0.1, -0.2, 0.3};
  g.voxel = 0.01;
  g.dims = {11, 9, 7};
  for (int z = 0; z < g.dims.z(); ++z)
    for (int y = 0; y < g.dims.y(); ++y)
      for (int x = 0; x < g.dims.x(); ++x) {
        const Eigen::Vector3d p = g.nodePosition(x, y, z);
        g.values.push_back(static_cast<float>(0.05 * std::sin(30 * p.x()) + 0.03 * std::cos(20 * p.y()) * p.z()));
      }
  return g;
}

sdf::SdfGrid linearGrid(const Eigen::Vector3d& a, double b) {
  sdf::SdfGrid g;
  g.origin = {-0.05, 0.0, 0.02};
  g.voxel = 0.005;
  g.dims = {12, 10, 8};
  for (int z = 0; z < g.dims.z(); ++z)
    for (int y = 0; y < g.dims.y(); ++y)
      for (int x = 0; x < g.dims.x(); ++x)
        g.values.push_back(static_cast<float>(a.dot(g.nodePosition(x, y, z)) + b));
  return g;
}

template <typename F>
Eigen::Vector3d centralDifference(const F& f, const Eigen::Vector3d& p, double eps) {
  Eigen::Vector3d d;
  for (int a = 0; a < 3; ++a) {
    Eigen::Vector3d u = p, v = p;
    u[a] += eps;
    v[a] -= eps;
    d[a] = (f(u) - f(v)) / (2 * eps);
  }
  return d;
}

// A point whose grid coordinates keep 0.1 voxel from cell faces, so +-eps stays in one cell.
Eigen::Vector3d pointInCell(const sdf::SdfGrid& g, std::mt19937& rng, int border = 0) {
  Eigen::Vector3d p;
  for (int a = 0; a < 3; ++a) {
    std::uniform_int_distribution<int> cell(border, g.dims[a] - 2 - border);
    std::uniform_real_distribution<double> frac(0.1, 0.9);
    p[a] = g.origin[a] + g.voxel * (cell(rng) + frac(rng));
  }
  return p;
}

Eigen::Vector3d jetSample(const sdf::SdfGrid& g, const Eigen::Vector3d& p, double* value, bool cubic = false) {
  const Jet q[3] = {Jet(p.x(), 0), Jet(p.y(), 1), Jet(p.z(), 2)};
  const Jet s = cubic ? g.sampleCubic(q) : g.sample(q);
  *value = s.a;
  return s.v;
}

}  // namespace

class TestSdfGrid : public QObject {
  Q_OBJECT
 private slots:
  void scalarPartOfJets();
  void nodesAreExact();
  void jetMatchesDoubleAndDifferences();
  void gradientOutsideTheBox();
  void outsideGrowsWithDistance();
  void cubicReproducesLinearFields();
  void cubicJetAndSmoothness();
};

void TestSdfGrid::scalarPartOfJets() {
  QCOMPARE(sdf::scalarPart(2.5), 2.5);
  QCOMPARE(sdf::scalarPart(Jet(1.25, 2)), 1.25);
  // Nested Jets (second derivatives) reach the innermost double.
  const ceres::Jet<Jet, 2> nested(Jet(-3.0, 1), 0);
  QCOMPARE(sdf::scalarPart(nested), -3.0);
}

void TestSdfGrid::nodesAreExact() {
  const auto g = wavyGrid();
  for (int z : {0, 3, 6})
    for (int y : {0, 4, 8})
      for (int x : {0, 5, 10}) {
        QCOMPARE(g.sample(g.nodePosition(x, y, z)), double(g.at(x, y, z)));
        QCOMPARE(g.sampleCubic(g.nodePosition(x, y, z)), double(g.at(x, y, z)));
      }
}

void TestSdfGrid::jetMatchesDoubleAndDifferences() {
  const auto g = wavyGrid();
  std::mt19937 rng(7);
  for (int n = 0; n < 200; ++n) {
    const Eigen::Vector3d p = pointInCell(g, rng);
    double value = 0;
    const Eigen::Vector3d jd = jetSample(g, p, &value);
    QCOMPARE(value, g.sample(p));
    const Eigen::Vector3d fd = centralDifference([&](const Eigen::Vector3d& u) { return g.sample(u); }, p, 1e-6);
    // Trilinear is a polynomial inside the cell: differences agree to rounding.
    QVERIFY2((jd - fd).norm() < 1e-6, qPrintable(QString::number((jd - fd).norm())));
    QVERIFY((jd - g.gradient(p)).norm() < 1e-12);
  }
}

void TestSdfGrid::gradientOutsideTheBox() {
  const auto g = wavyGrid();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> off(0.003, 0.05);
  for (int n = 0; n < 100; ++n) {
    Eigen::Vector3d p = pointInCell(g, rng);
    // Push one or two coordinates beyond the box, on either side.
    const int a = n % 3, b = (n / 3) % 3;
    p[a] = (n % 2 ? g.boxMax()[a] + off(rng) : g.origin[a] - off(rng));
    if (n % 5 == 0 && b != a) p[b] = g.boxMax()[b] + off(rng);
    double value = 0;
    const Eigen::Vector3d jd = jetSample(g, p, &value);
    QCOMPARE(value, g.sample(p));
    const Eigen::Vector3d fd = centralDifference([&](const Eigen::Vector3d& u) { return g.sample(u); }, p, 1e-7);
    QVERIFY2((jd - fd).norm() < 1e-6, qPrintable(QString::number((jd - fd).norm())));
    QVERIFY((jd - g.gradient(p)).norm() < 1e-12);
  }
}

void TestSdfGrid::outsideGrowsWithDistance() {
  const auto g = wavyGrid();
  const Eigen::Vector3d centre = 0.5 * (g.origin + g.boxMax());
  const double lo = *std::min_element(g.values.begin(), g.values.end());
  const double hi = *std::max_element(g.values.begin(), g.values.end());
  for (const Eigen::Vector3d& dir : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, -1, 0),
                                    Eigen::Vector3d(1, 1, 1).normalized(), Eigen::Vector3d(-0.3, 0.2, -1).normalized()}) {
    // Where the ray leaves the box: the largest t with centre + t dir inside.
    double tExit = 1e9;
    for (int a = 0; a < 3; ++a)
      if (dir[a] != 0) tExit = std::min(tExit, ((dir[a] > 0 ? g.boxMax()[a] : g.origin[a]) - centre[a]) / dir[a]);
    const Eigen::Vector3d exit = centre + tExit * dir;
    // Continuous across the box face.
    QVERIFY(std::abs(g.sample(Eigen::Vector3d(exit + 1e-9 * dir)) - g.sample(Eigen::Vector3d(exit - 1e-9 * dir))) < 1e-7);
    double previous = g.sample(exit);
    for (double t = 0.005; t < 1.0; t += 0.005) {
      const Eigen::Vector3d p = exit + t * dir;
      const double v = g.sample(p);
      QVERIFY(v > previous);
      previous = v;
      // The value at the nearest box point (within the grid's range) plus the distance to it.
      const Eigen::Vector3d q = p.cwiseMax(g.origin).cwiseMin(g.boxMax());
      const double atBox = v - (p - q).norm();
      QVERIFY(atBox >= lo - 1e-9 && atBox <= hi + 1e-9);
    }
    QVERIFY(previous > 0.5);
  }
}

void TestSdfGrid::cubicReproducesLinearFields() {
  const Eigen::Vector3d a(0.7, -0.4, 0.2);
  const auto g = linearGrid(a, 0.01);
  std::mt19937 rng(3);
  for (int n = 0; n < 100; ++n) {
    // Cells with all four taps inside the grid: away from the replicated border.
    const Eigen::Vector3d p = pointInCell(g, rng, 1);
    QVERIFY(std::abs(g.sampleCubic(p) - (a.dot(p) + 0.01)) < 1e-6);
    double value = 0;
    const Eigen::Vector3d jd = jetSample(g, p, &value, true);
    QVERIFY((jd - a).norm() < 1e-4);
  }
}

void TestSdfGrid::cubicJetAndSmoothness() {
  const auto g = wavyGrid();
  std::mt19937 rng(5);
  const auto cubic = [&](const Eigen::Vector3d& u) { return g.sampleCubic(u); };
  for (int n = 0; n < 100; ++n) {
    const Eigen::Vector3d p = pointInCell(g, rng);
    double value = 0;
    const Eigen::Vector3d jd = jetSample(g, p, &value, true);
    QCOMPARE(value, g.sampleCubic(p));
    const Eigen::Vector3d fd = centralDifference(cubic, p, 1e-6);
    QVERIFY2((jd - fd).norm() < 1e-6, qPrintable(QString::number((jd - fd).norm())));
  }
  // Catmull-Rom is C1: the derivative is the same just before and after a cell face, while
  // the trilinear one jumps there.
  const Eigen::Vector3d face = g.nodePosition(5, 4, 3) + Eigen::Vector3d(0, 0.3, 0.6) * g.voxel;
  double v1 = 0, v2 = 0;
  const Eigen::Vector3d before = jetSample(g, face - Eigen::Vector3d(1e-9, 0, 0), &v1, true);
  const Eigen::Vector3d after = jetSample(g, face + Eigen::Vector3d(1e-9, 0, 0), &v2, true);
  QVERIFY2((before - after).norm() < 1e-5, qPrintable(QString::number((before - after).norm())));
  const Eigen::Vector3d linBefore = jetSample(g, face - Eigen::Vector3d(1e-9, 0, 0), &v1);
  const Eigen::Vector3d linAfter = jetSample(g, face + Eigen::Vector3d(1e-9, 0, 0), &v2);
  QVERIFY((linBefore - linAfter).norm() > 0.01);
}

QTEST_GUILESS_MAIN(TestSdfGrid)
#include "test_sdf_grid.moc"
