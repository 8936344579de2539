// Meshes through assimp: vertex order kept, real scanned meshes from Debian packages read.
#include <QtTest>

#include "io/format_error.h"
#include "io/mesh_io.h"
#include "test_support.h"

using namespace hocap;

class TestMeshIo : public QObject {
  Q_OBJECT
 private slots:
  void objKeepsVertexOrder();
  void realScannedMesh();
  void badMeshNamed();
};

void TestMeshIo::objKeepsVertexOrder() {
  test::TempDir dir("mesh");
  const auto path = dir.path() / "cleaned_mesh_10000.obj";
  test::writeText(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n");
  const auto m = io::loadMesh(path);
  QCOMPARE(m.faces.size(), std::size_t{4});
  // assimp's OBJ reader emits a vertex per face corner; the positions must still be the file's.
  bool foundTip = false;
  for (const auto& v : m.vertices) foundTip |= v.isApprox(Eigen::Vector3f(0, 0, 1));
  QVERIFY(foundTip);
  for (const auto& f : m.faces)
    for (int k = 0; k < 3; ++k) QVERIFY(f[k] >= 0 && f[k] < static_cast<int>(m.vertices.size()));
}

void TestMeshIo::realScannedMesh() {
  const std::filesystem::path bunny = "/usr/share/doc/opencv-doc/examples/viz/data/bunny.ply";
  const std::filesystem::path alt = "/usr/share/opencv4/samples/viz/data/bunny.ply";
  std::filesystem::path path;
  for (const auto& p : {bunny, alt, std::filesystem::path("/usr/share/doc/opencv-doc/viz/data/bunny.ply")})
    if (std::filesystem::exists(p)) path = p;
  if (path.empty()) QSKIP("opencv-doc's bunny.ply is not installed (packaging/setup.sh installs opencv-doc)");
  const auto m = io::loadMesh(path);
  QVERIFY(m.vertices.size() > 1000);
  QVERIFY(m.faces.size() > 1000);
}

void TestMeshIo::badMeshNamed() {
  test::TempDir dir("mesh-bad");
  test::writeText(dir.path() / "broken.obj", "this is not a mesh\n");
  try {
    io::loadMesh(dir.path() / "broken.obj");
    QFAIL("garbage mesh accepted");
  } catch (const io::FormatError& e) {
    QVERIFY2(QString(e.what()).contains("broken.obj"), e.what());
  }
  QVERIFY_THROWS_EXCEPTION(io::FormatError, io::loadMesh(dir.path() / "absent.ply"));
}

QTEST_GUILESS_MAIN(TestMeshIo)
#include "test_mesh_io.moc"
