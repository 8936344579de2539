// Baked grids against analytic distances: a sphere (up to its chord error), a cube (exact),
// an open box (signs away from the hole), bad meshes refused, the thread count irrelevant,
// and the real parasaurolophus scan sampling to zero on its own vertices.
#include <QElapsedTimer>
#include <QtTest>

#include <cstring>
#include <filesystem>
#include <random>
#include <stdexcept>

#include "io/format_error.h"
#include "io/mesh_io.h"
#include "sdf/sdf_bake.h"
#include "test_sdf_support.h"

using namespace hocap;

namespace {

const Eigen::Vector3f kCentre(0.01f, -0.02f, 0.03f);

template <typename F>
void forEachNode(const sdf::SdfGrid& g, const F& f) {
  for (int z = 0; z < g.dims.z(); ++z)
    for (int y = 0; y < g.dims.y(); ++y)
      for (int x = 0; x < g.dims.x(); ++x) f(g.nodePosition(x, y, z), double(g.at(x, y, z)));
}

bool sameSign(double a, double b) { return (a < 0) == (b < 0); }

// Checks inside a per-node lambda, where QVERIFY would only leave the lambda: counts the
// misses and keeps the first one for the message.
struct Misses {
  int count = 0;
  QString first;
  void check(bool ok, const Eigen::Vector3d& p, double got, double want) {
    if (ok || count++) return;
    first = QString("at (%1, %2, %3): %4 vs %5").arg(p.x()).arg(p.y()).arg(p.z()).arg(got).arg(want);
  }
};

}  // namespace

class TestSdfBake : public QObject {
  Q_OBJECT
 private slots:
  void gridCoversMeshWithMargin();
  void sphereMatchesAnalytic();
  void cubeIsExact();
  void sharpEdgesKeepTheirSign();
  void openBoxSignsAwayFromHole();
  void badInputRefused();
  void threadCountDoesNotMatter();
  void parasaurolophusVerticesOnZero();
  void openScanBakesUnsignedClosedMeshSigned();
};

void TestSdfBake::gridCoversMeshWithMargin() {
  const auto cube = test::sdfCube(kCentre, 0.05f);
  sdf::BakeOptions o;
  o.voxel = 0.003;
  const auto g = sdf::bakeSdf(cube, o);
  QCOMPARE(g.voxel, 0.003);
  QCOMPARE(g.values.size(), std::size_t(g.dims.prod()));
  for (int a = 0; a < 3; ++a) {
    QVERIFY(g.origin[a] <= kCentre[a] - 0.05 - o.margin + 1e-7);
    QVERIFY(g.boxMax()[a] >= kCentre[a] + 0.05 + o.margin - 1e-7);
    QVERIFY(g.boxMax()[a] < kCentre[a] + 0.05 + o.margin + o.voxel);
  }
}

void TestSdfBake::sphereMatchesAnalytic() {
  const double r = 0.05;
  const int rings = 64, segments = 128;
  const auto sphere = test::sdfSphere(kCentre, float(r), rings, segments);
  QVERIFY(test::signedVolume6(sphere) > 0);
  const sdf::BakeOptions o;
  const auto g = sdf::bakeSdf(sphere, o);
  // The faces lie inside the sphere by at most the sagitta of the longest edge's angle.
  const double chord = r * (1 - std::cos(M_PI / rings)) + 1e-6;
  const Eigen::Vector3d c = kCentre.cast<double>();
  int nearNodes = 0, farNodes = 0;
  double worstNear = 0, worstFar = 0;
  Misses misses;
  forEachNode(g, [&](const Eigen::Vector3d& p, double v) {
    const double rho = (p - c).norm(), a = rho - r;
    if (std::abs(a) > chord) misses.check(sameSign(v, a), p, v, a);
    if (std::abs(a) < o.band - chord) {
      ++nearNodes;
      worstNear = std::max(worstNear, std::abs(v - a));
    } else {
      ++farNodes;
      worstFar = std::max(worstFar, std::abs(v - a));
    }
  });
  QVERIFY2(misses.count == 0, qPrintable(QString::number(misses.count) + " nodes, first " + misses.first));
  QVERIFY(nearNodes > 10000 && farNodes > 10000);
  QVERIFY2(worstNear <= chord, qPrintable(QString::number(worstNear)));
  // Far nodes come from the 4x coarse grid, refined where it misses by over half a voxel.
  QVERIFY2(worstFar < 0.0015, qPrintable(QString::number(worstFar)));
  QVERIFY(std::abs(g.sample(c) + r) < 0.002);  // the cone tip of the field

  // Between nodes near the surface: within the chord error plus half a voxel.
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1), shell(-o.band, o.band);
  for (int n = 0; n < 2000; ++n) {
    const Eigen::Vector3d dir = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const double a = shell(rng);
    const Eigen::Vector3d p = c + (r + a) * dir;
    QVERIFY(std::abs(g.sample(p) - a) < chord + o.voxel / 2);
    if (std::abs(a) > 0.002) QVERIFY(sameSign(g.sample(p), a));
  }
}

void TestSdfBake::cubeIsExact() {
  const double h = 0.05;
  const auto cube = test::sdfCube(kCentre, float(h));
  QCOMPARE(cube.faces.size(), std::size_t{12});
  QVERIFY(test::signedVolume6(cube) > 0);
  const sdf::BakeOptions o;
  const auto g = sdf::bakeSdf(cube, o);
  const Eigen::Vector3d c = kCentre.cast<double>();
  double worstNear = 0, worstFar = 0;
  int inside = 0, outside = 0;
  Misses misses;
  forEachNode(g, [&](const Eigen::Vector3d& p, double v) {
    const double a = test::boxDistance(p, c, h);
    if (std::abs(a) > 1e-5) misses.check(sameSign(v, a), p, v, a);
    if (std::abs(a) < o.band) worstNear = std::max(worstNear, std::abs(v - a));
    else worstFar = std::max(worstFar, std::abs(v - a));
    (a < 0 ? inside : outside)++;
  });
  QVERIFY2(misses.count == 0, qPrintable(QString::number(misses.count) + " nodes, first " + misses.first));
  QVERIFY(inside > 1000 && outside > 1000);
  QVERIFY2(worstNear < 1e-6, qPrintable(QString::number(worstNear)));  // float rounding only
  // Inside, the field is a max of planes: trilinear over a 4-voxel coarse cell misses its
  // creases by up to a quarter of the cell.
  QVERIFY2(worstFar < 0.0025, qPrintable(QString::number(worstFar)));

  // Facing a face the distance is linear in p, so even between nodes it is exact.
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> across(-0.8 * h, 0.8 * h), depth(-o.band + 0.003, o.band - 0.003);
  for (int n = 0; n < 1000; ++n) {
    const int axis = n % 3;
    const double side = (n / 3) % 2 ? 1 : -1;
    Eigen::Vector3d p = c + Eigen::Vector3d(across(rng), across(rng), across(rng));
    const double d = depth(rng);
    p[axis] = c[axis] + side * (h + d);
    QVERIFY2(std::abs(g.sample(p) - d) < 1e-6, qPrintable(QString("%1 vs %2").arg(g.sample(p)).arg(d)));
  }
}

void TestSdfBake::sharpEdgesKeepTheirSign() {
  const auto tet = test::sdfTetrahedron(kCentre, 0.05f);
  QVERIFY(test::signedVolume6(tet) > 0);
  sdf::BakeOptions o;
  o.band = 0.02;
  const auto g = sdf::bakeSdf(tet, o);
  // A convex solid: inside is under every face plane, and there the distance is the nearest
  // plane's; outside it lies between the farthest plane and the nearest vertex.
  std::vector<std::pair<Eigen::Vector3d, double>> planes;
  for (const auto& f : tet.faces) {
    const Eigen::Vector3d a = tet.vertices[f[0]].cast<double>(), b = tet.vertices[f[1]].cast<double>(),
                          c = tet.vertices[f[2]].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    planes.emplace_back(n, n.dot(a));
  }
  int outsideNear = 0;
  Misses misses;
  forEachNode(g, [&](const Eigen::Vector3d& p, double v) {
    double plane = -1e9, vertex = 1e9;
    for (const auto& [n, off] : planes) plane = std::max(plane, n.dot(p) - off);
    for (const auto& q : tet.vertices) vertex = std::min(vertex, (p - q.cast<double>()).norm());
    if (std::abs(plane) < 1e-5) return;
    misses.check(sameSign(v, plane), p, v, plane);
    if (plane < 0 && plane > -o.band) misses.check(std::abs(v - plane) < 1e-6, p, v, plane);
    if (plane > 0 && vertex < o.band) {
      ++outsideNear;
      misses.check(v >= plane - 1e-6 && v <= vertex + 1e-6, p, v, plane);
    }
  });
  QVERIFY2(misses.count == 0, qPrintable(QString::number(misses.count) + " nodes, first " + misses.first));
  QVERIFY(outsideNear > 1000);
}

void TestSdfBake::openBoxSignsAwayFromHole() {
  const double h = 0.05;
  const auto box = test::sdfCube(kCentre, float(h), false);
  QCOMPARE(box.faces.size(), std::size_t{10});
  // Four of its 17 edges are open: Auto would bake it unsigned; the pseudo-normals' signs
  // are what this checks.
  sdf::BakeOptions o;
  o.sign = sdf::BakeOptions::Sign::Signed;
  QVERIFY(!sdf::bakesSigned(box, {}));
  const auto g = sdf::bakeSdf(box, o);
  const Eigen::Vector3d c = kCentre.cast<double>();
  const double top = c.z() + h;
  int checked = 0;
  Misses misses;
  forEachNode(g, [&](const Eigen::Vector3d& p, double v) {
    const double a = test::boxDistance(p, c, h);
    const bool belowHole = p.z() < top - 0.01;
    const bool besideBox = std::max(std::abs(p.x() - c.x()), std::abs(p.y() - c.y())) > h + 0.01;
    if (!belowHole && !besideBox) return;  // above the opening the sign has no right answer
    ++checked;
    if (std::abs(a) > 1e-5) misses.check(sameSign(v, a), p, v, a);
    // Farther than the band from the missing face, the nearest surface is one that is there.
    if (std::abs(a) < o.band && p.z() < top - o.band) misses.check(std::abs(v - a) < 1e-6, p, v, a);
  });
  QVERIFY2(misses.count == 0, qPrintable(QString::number(misses.count) + " nodes, first " + misses.first));
  QVERIFY(checked > g.dims.prod() / 2);
}

void TestSdfBake::badInputRefused() {
  QVERIFY_THROWS_EXCEPTION(io::FormatError, sdf::bakeSdf(io::TriangleMesh{}));
  auto noFaces = test::sdfCube(kCentre, 0.05f);
  noFaces.faces.clear();
  QVERIFY_THROWS_EXCEPTION(io::FormatError, sdf::bakeSdf(noFaces));
  auto noVertices = test::sdfCube(kCentre, 0.05f);
  noVertices.vertices.clear();
  QVERIFY_THROWS_EXCEPTION(io::FormatError, sdf::bakeSdf(noVertices));
  auto badIndex = test::sdfCube(kCentre, 0.05f);
  badIndex.faces.back()[2] = 8;
  QVERIFY_THROWS_EXCEPTION(io::FormatError, sdf::bakeSdf(badIndex));
  io::TriangleMesh flat;
  flat.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  flat.faces = {{0, 1, 2}};
  QVERIFY_THROWS_EXCEPTION(io::FormatError, sdf::bakeSdf(flat));

  sdf::BakeOptions zero;
  zero.voxel = 0;
  QVERIFY_THROWS_EXCEPTION(std::invalid_argument, sdf::bakeSdf(test::sdfCube(kCentre, 0.05f), zero));
  // A mesh in millimetres baked at 2 mm "metres" would need a grid far beyond memory.
  sdf::BakeOptions tiny;
  tiny.voxel = 1e-6;
  QVERIFY_THROWS_EXCEPTION(std::invalid_argument, sdf::bakeSdf(test::sdfCube(kCentre, 0.05f), tiny));
}

void TestSdfBake::threadCountDoesNotMatter() {
  const auto sphere = test::sdfSphere(kCentre, 0.04f, 24, 48);
  sdf::BakeOptions o;
  o.voxel = 0.003;
  o.threads = 1;
  const auto one = sdf::bakeSdf(sphere, o);
  o.threads = 2;
  const auto two = sdf::bakeSdf(sphere, o);
  o.threads = 5;
  const auto five = sdf::bakeSdf(sphere, o);
  QCOMPARE(one.dims, two.dims);
  QCOMPARE(one.origin, two.origin);
  QCOMPARE(one.values.size(), two.values.size());
  QVERIFY(std::memcmp(one.values.data(), two.values.data(), one.values.size() * sizeof(float)) == 0);
  QVERIFY(std::memcmp(one.values.data(), five.values.data(), one.values.size() * sizeof(float)) == 0);
}

void TestSdfBake::parasaurolophusVerticesOnZero() {
  const std::filesystem::path file = "/usr/share/doc/opencv-doc/examples/surface_matching/data/parasaurolophus_6700.ply";
  if (!std::filesystem::exists(file)) QSKIP("opencv-doc's parasaurolophus_6700.ply is not installed");
  auto mesh = io::loadMesh(file);
  for (auto& v : mesh.vertices) v *= 0.001f;  // the scan is in millimetres
  QCOMPARE(mesh.vertices.size(), std::size_t{6700});
  sdf::BakeOptions o;
  o.threads = 2;
  o.sign = sdf::BakeOptions::Sign::Signed;  // the signed bake's accuracy; Auto bakes it unsigned
  QElapsedTimer timer;
  timer.start();
  const auto g = sdf::bakeSdf(mesh, o);
  const auto ms = timer.elapsed();
  qInfo("parasaurolophus %dx%dx%d at 2 mm: %lld ms on 2 threads", g.dims.x(), g.dims.y(), g.dims.z(),
        static_cast<long long>(ms));
  QVERIFY2(ms < 20000, qPrintable(QString::number(ms)));

  // On the surface the exact field is zero. Trilinear over 2 mm cells keeps it under 1 mm
  // except where a feature thinner than a voxel passes between nodes (a handful of vertices
  // of the crest); nowhere can it exceed the distance to the cell's corners, sqrt(3)/2 voxel.
  double worst = 0;
  int overOneMm = 0;
  for (const auto& v : mesh.vertices) {
    const double d = std::abs(g.sample(Eigen::Vector3d(v.cast<double>())));
    worst = std::max(worst, d);
    overOneMm += d >= 0.001;
  }
  QVERIFY2(overOneMm <= 6, qPrintable(QString::number(overOneMm)));  // 0.1% of the vertices
  QVERIFY2(worst < 0.5 * std::sqrt(3.0) * o.voxel, qPrintable(QString::number(worst)));

  // A few millimetres out along the scan's normals is outside (positive) nearly everywhere:
  // the scan is open (about 4400 boundary edges), so near its holes some signs flip.
  if (mesh.normals.size() == mesh.vertices.size()) {
    int positive = 0;
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      const Eigen::Vector3d p = mesh.vertices[i].cast<double>() + 0.003 * mesh.normals[i].cast<double>().normalized();
      positive += g.sample(p) > 0;
    }
    QVERIFY2(positive > 0.9 * double(mesh.vertices.size()), qPrintable(QString::number(positive)));
  }
}

void TestSdfBake::openScanBakesUnsignedClosedMeshSigned() {
  const auto sphere = test::sdfSphere(kCentre, 0.04f, 24, 48);
  sdf::BakeOptions o;
  o.voxel = 0.004;
  const auto closed = sdf::bakeSdf(sphere, o);
  QVERIFY(closed.is_signed);
  QVERIFY(closed.sample(kCentre.cast<double>()) < -0.03);
  // The same sphere with its lower half cut away is open along half its edges.
  io::TriangleMesh cup = sphere;
  std::erase_if(cup.faces, [&](const Eigen::Vector3i& f) { return cup.vertices[static_cast<std::size_t>(f[0])].z() < kCentre.z(); });
  QVERIFY(!sdf::bakesSigned(cup, o));
  const auto open = sdf::bakeSdf(cup, o);
  QVERIFY(!open.is_signed);
  QVERIFY(*std::min_element(open.values.begin(), open.values.end()) >= 0);
  // Unsigned keeps the distance: the centre is 4 cm from the remaining half.
  QVERIFY(std::abs(open.sample(kCentre.cast<double>()) - 0.04) < 0.002);
  o.sign = sdf::BakeOptions::Sign::Signed;
  QVERIFY(sdf::bakeSdf(cup, o).is_signed);
}

QTEST_GUILESS_MAIN(TestSdfBake)
#include "test_sdf_bake.moc"
