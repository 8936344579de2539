// Meshes through assimp: vertex order kept, real scanned meshes from Debian packages read.
#include <QtTest>
#include <QElapsedTimer>
#include <fstream>

#include <cstring>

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
  void faceIndexOutOfRange_data();
  void faceIndexOutOfRange();
  void textureInsideKept();
  void textureOutsideLeftOut_data();
  void textureOutsideLeftOut();
  void mtllibOutsideNotRead();
  void headerCountBeyondFile_data();
  void headerCountBeyondFile();
  void nonFiniteVertex();
  void fuzzedPlyHeaders_data();
  void fuzzedPlyHeaders();
  void objWithNulBytesRefused();
  void fromMemoryReadsNoOtherFile();
  void unknownFormatRefused();
};

namespace {

std::vector<std::byte> bytesOf(const std::string& s) {
  std::vector<std::byte> out(s.size());
  std::memcpy(out.data(), s.data(), s.size());
  return out;
}

template <typename F>
QString formatErrorOf(F&& f) {
  try {
    f();
  } catch (const io::FormatError& e) {
    return QString::fromStdString(e.what());
  }
  return {};
}

}  // namespace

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

void TestMeshIo::faceIndexOutOfRange_data() {
  QTest::addColumn<QString>("name");
  QTest::addColumn<QString>("text");
  QTest::newRow("obj") << "face99.obj" << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n";
  QTest::newRow("ply") << "face99.ply"
                       << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                          "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 99\n";
}

// A face naming vertex 99 of 3: refused naming the file, from a file and from memory alike,
// never a mesh whose face indexes past its vertices (assimp's PLY reader passes such a face on;
// its OFF reader clamps the index itself, so OFF is not listed).
void TestMeshIo::faceIndexOutOfRange() {
  QFETCH(QString, name);
  QFETCH(QString, text);
  test::TempDir dir("mesh-face");
  const auto path = dir.path() / name.toStdString();
  test::writeText(path, text.toStdString());
  const QString fromFile = formatErrorOf([&] { io::loadMesh(path); });
  QVERIFY2(fromFile.contains(name), qPrintable("accepted or unnamed: " + fromFile));
  const auto ext = path.extension().string().substr(1);
  const QString fromMemory = formatErrorOf([&] { io::loadMeshFromMemory(bytesOf(text.toStdString()), ext, "memory." + ext); });
  QVERIFY2(fromMemory.contains("memory." + QString::fromStdString(ext)), qPrintable("accepted or unnamed: " + fromMemory));
}

void TestMeshIo::textureInsideKept() {
  test::TempDir dir("mesh-tex");
  const auto folder = dir.path() / "models/obj";
  test::writeText(folder / "textured_mesh.mtl", "newmtl m\nmap_Kd textured_mesh_0.png\n");
  test::writeText(folder / "textured_mesh_0.png", "png");
  test::writeText(folder / "textured_mesh.obj", "mtllib textured_mesh.mtl\nusemtl m\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n");
  const auto m = io::loadMesh(folder / "textured_mesh.obj");
  QCOMPARE(m.texture.filename().string(), std::string("textured_mesh_0.png"));
  QVERIFY(std::filesystem::equivalent(m.texture, folder / "textured_mesh_0.png"));
  QVERIFY(m.problems.empty());
}

void TestMeshIo::textureOutsideLeftOut_data() {
  QTest::addColumn<QString>("how");
  QTest::newRow("dot-dot") << "dotdot";
  QTest::newRow("absolute") << "absolute";
  QTest::newRow("symlink") << "symlink";
}

// map_Kd ../../secret.png (or its absolute path, or a link in the folder pointing to it): the
// mesh loads untextured with a problem, and the secret is never named as its texture (object
// attach would copy it into the recording, the viewer would read it).
void TestMeshIo::textureOutsideLeftOut() {
  QFETCH(QString, how);
  test::TempDir dir("mesh-secret");
  const auto folder = dir.path() / "a/b";
  const auto secret = dir.path() / "secret.png";
  test::writeText(secret, "secret");
  std::string map = "../../secret.png";
  if (how == "absolute") map = secret.string();
  if (how == "symlink") {
    std::filesystem::create_directories(folder);
    std::filesystem::create_symlink(secret, folder / "tex.png");
    map = "tex.png";
  }
  test::writeText(folder / "m.mtl", "newmtl m\nmap_Kd " + map + "\n");
  test::writeText(folder / "m.obj", "mtllib m.mtl\nusemtl m\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n");
  const auto m = io::loadMesh(folder / "m.obj");
  QVERIFY2(m.texture.empty(), m.texture.c_str());
  QCOMPARE(m.faces.size(), std::size_t(1));
  QCOMPARE(m.problems.size(), std::size_t(1));
  QVERIFY2(QString::fromStdString(m.problems[0]).contains("m.obj"), m.problems[0].c_str());
}

// mtllib ../outside.mtl: assimp is not let to open it at all.
void TestMeshIo::mtllibOutsideNotRead() {
  test::TempDir dir("mesh-mtllib");
  const auto folder = dir.path() / "a";
  test::writeText(dir.path() / "outside.mtl", "newmtl m\nmap_Kd tex.png\n");
  test::writeText(folder / "tex.png", "png");
  test::writeText(folder / "m.obj", "mtllib ../outside.mtl\nusemtl m\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n");
  const auto m = io::loadMesh(folder / "m.obj");
  QVERIFY2(m.texture.empty(), m.texture.c_str());  // it would come from the outside .mtl
  QCOMPARE(m.faces.size(), std::size_t(1));
}

void TestMeshIo::headerCountBeyondFile_data() {
  QTest::addColumn<QString>("name");
  QTest::addColumn<QString>("text");
  QTest::newRow("ply vertices") << "huge.ply"
                                << "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\n"
                                   "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  QTest::newRow("ply faces") << "faces.ply"
                             << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                                "element face 3000000000\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  QTest::newRow("off") << "huge.off" << "OFF\n2000000000 2000000000 0\n0 0 0\n";
}

// A header count larger than the file: refused before assimp allocates for it.
void TestMeshIo::headerCountBeyondFile() {
  QFETCH(QString, name);
  QFETCH(QString, text);
  test::TempDir dir("mesh-count");
  const auto path = dir.path() / name.toStdString();
  test::writeText(path, text.toStdString());
  QElapsedTimer t;
  t.start();
  const QString e = formatErrorOf([&] { io::loadMesh(path); });
  QVERIFY2(e.contains(name) && e.contains("header"), qPrintable("not refused by its header: " + e));
  QVERIFY(t.elapsed() < 5000);
}

void TestMeshIo::nonFiniteVertex() {
  test::TempDir dir("mesh-nan");
  test::writeText(dir.path() / "nan.off", "OFF\n3 1 0\nnan 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  const QString e = formatErrorOf([&] { io::loadMesh(dir.path() / "nan.off"); });
  QVERIFY2(e.contains("nan.off") && e.contains("finite"), qPrintable("accepted: " + e));
}

// From memory there is no folder: an mtllib is not opened, a texture kept only as a plain name.
void TestMeshIo::fromMemoryReadsNoOtherFile() {
  test::TempDir dir("mesh-memory");
  test::writeText(dir.path() / "outside.mtl", "newmtl m\nmap_Kd tex.png\n");
  const std::string obj = "mtllib " + (dir.path() / "outside.mtl").string() +
                          "\nusemtl m\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n";
  const auto m = io::loadMeshFromMemory(bytesOf(obj), "obj", "memory.obj");
  QVERIFY2(m.texture.empty(), m.texture.c_str());
  QCOMPARE(m.faces.size(), std::size_t(1));
}

// An extension no reader claims would leave assimp to guess the reader from the content; the
// checks are keyed by format, so such a file is refused, naming it. Case does not matter.
void TestMeshIo::unknownFormatRefused() {
  test::TempDir dir("mesh-format");
  const std::string ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                          "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  test::writeText(dir.path() / "tri.dat", ply);
  const QString e = formatErrorOf([&] { io::loadMesh(dir.path() / "tri.dat"); });
  QVERIFY2(e.contains("tri.dat") && e.contains("'dat' is not read"), qPrintable(e));
  test::writeText(dir.path() / "TRI.PLY", ply);
  QCOMPARE(io::loadMesh(dir.path() / "TRI.PLY").faces.size(), std::size_t(1));
  test::writeText(dir.path() / "bad.PLY", "pLy" + ply.substr(3));
  const QString bad = formatErrorOf([&] { io::loadMesh(dir.path() / "bad.PLY"); });
  QVERIFY2(bad.contains("bad.PLY") && bad.contains("begin with the line 'ply'"), qPrintable(bad));
}

// Headers fuzz_mesh found: assimp copied garbage for 20 s on a misspelt element line with a huge
// count, and looped for minutes on a "PLY" without end_header. Both are refused before assimp.
void TestMeshIo::fuzzedPlyHeaders_data() {
  QTest::addColumn<QString>("file");
  QTest::newRow("garbled element count") << "ply_garbled_element_count.bin";
  QTest::newRow("no end_header") << "ply_without_end_header.bin";
  // assimp looped on these for over a minute: a garbled element name, a count that is no number.
  QTest::newRow("garbled element name") << "ply_garbled_element_name_loop.bin";
  QTest::newRow("count not a number") << "ply_count_not_a_number_loop.bin";
  // An OFF face naming vertex 1000 of 3: assimp's post-processing wrote out of bounds (SEGV).
  QTest::newRow("OFF face beyond the vertices") << "off_face_index_beyond_vertices_segv.bin";
  // A PLY face naming vertex 99 of 2: assimp's triangulation aborted.
  QTest::newRow("PLY face beyond the vertices") << "ply_face_index_beyond_vertices_abort.bin";
  // A .ply beginning "pLy" with 4e9 vertices: assimp's reader took it and allocated 48 GB.
  QTest::newRow("PLY magic in mixed case") << "ply_magic_mixed_case_oom.bin";
  // "OFF3" then 2e9 vertices and faces in 36 bytes: assimp's OFF reader asked for 48 GB.
  QTest::newRow("OFF keyword with a suffix") << "off_keyword_with_suffix_oom.bin";
}

void TestMeshIo::fuzzedPlyHeaders() {
  QFETCH(QString, file);
  const auto path = std::filesystem::path(HOCAP_SOURCE_DIR) / "tests/fuzz/corpus/mesh" / file.toStdString();
  std::ifstream in(path, std::ios::binary);
  std::vector<std::byte> bytes;
  for (char c; in.get(c);) bytes.push_back(static_cast<std::byte>(c));
  QVERIFY(bytes.size() > 1);
  bytes.erase(bytes.begin());  // the harness's format byte
  const std::string hint = file.startsWith("off") ? "off" : "ply";
  QVERIFY_THROWS_EXCEPTION(io::FormatError, io::loadMeshFromMemory(bytes, hint, "fuzzed." + hint));
  // A loop in assimp (these inputs kept it busy for minutes) shows as the suite's time-out.
}

// fuzz_mesh: an OBJ with NUL bytes after an mtllib line made assimp's OBJ parser read past its
// buffer (SEGV). OBJ is text: refused, from memory and from a file.
void TestMeshIo::objWithNulBytesRefused() {
  // And a line "map_dt" after "mtllib ./" (no NUL): assimp took it for a material library (SEGV).
  for (const char* file : {"obj_nul_bytes_min.bin", "obj_nul_bytes_segv.bin", "obj_stray_map_statement_min.bin", "obj_stray_map_statement_segv.bin"}) {
    const auto path = std::filesystem::path(HOCAP_SOURCE_DIR) / "tests/fuzz/corpus/mesh" / file;
    std::ifstream in(path, std::ios::binary);
    std::vector<std::byte> bytes;
    for (char c; in.get(c);) bytes.push_back(static_cast<std::byte>(c));
    QVERIFY(bytes.size() > 1);
    bytes.erase(bytes.begin());  // the harness's format byte
    try {
      io::loadMeshFromMemory(bytes, "obj", "fuzzed.obj");
      QFAIL("accepted");
    } catch (const io::FormatError& e) {
      QVERIFY2(std::string(e.what()).find("NUL") != std::string::npos || std::string(e.what()).find("no OBJ statement") != std::string::npos, e.what());
    }
    test::TempDir dir("mesh-nul");
    const auto onDisk = dir.path() / "mesh.obj";
    test::writeText(onDisk, std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
    QVERIFY_THROWS_EXCEPTION(io::FormatError, io::loadMesh(onDisk));
  }
}

QTEST_GUILESS_MAIN(TestMeshIo)
#include "test_mesh_io.moc"
