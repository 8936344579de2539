// The SDF cache: keyed by mesh content and options, loaded (not rebaked) the second time,
// and never trusted when truncated, corrupted or not a cache file at all.
#include <QElapsedTimer>
#include <QtTest>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "sdf/sdf_bake.h"
#include "test_sdf_support.h"
#include "test_support.h"

using namespace hocap;

namespace {

const Eigen::Vector3f kCentre(0.0f, 0.01f, 0.02f);
constexpr std::size_t kHeaderBytes = 112;  // magic .. value count, see core/sdf/sdf_cache.cpp

std::vector<char> readBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeBytes(const std::filesystem::path& p, const std::vector<char>& b) {
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(b.data(), static_cast<std::streamsize>(b.size()));
}

// The trailing checksum, recomputed independently: 64-bit FNV-1a of the bytes before it.
void resealChecksum(std::vector<char>& b) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t i = 0; i + 8 < b.size(); ++i) {
    h ^= static_cast<unsigned char>(b[i]);
    h *= 0x100000001b3ull;
  }
  std::memcpy(b.data() + b.size() - 8, &h, 8);
}

bool identical(const sdf::SdfGrid& a, const sdf::SdfGrid& b) {
  return a.dims == b.dims && a.origin == b.origin && a.voxel == b.voxel && a.values.size() == b.values.size() &&
         std::memcmp(a.values.data(), b.values.data(), a.values.size() * sizeof(float)) == 0;
}

sdf::BakeOptions options() {
  sdf::BakeOptions o;
  o.voxel = 0.003;
  return o;
}

}  // namespace

class TestSdfCache : public QObject {
  Q_OBJECT
 private slots:
  void hashFollowsContent();
  void secondCallLoadsTheFile();
  void keyIncludesOptions();
  void truncatedFileIsRebaked();
  void corruptFileIsRebaked();
  void unwritableCacheStillBakes();
};

void TestSdfCache::hashFollowsContent() {
  const auto a = test::sdfSphere(kCentre, 0.04f, 16, 32);
  const auto h = sdf::meshContentHash(a);
  QCOMPARE(h.size(), std::size_t{16});
  QVERIFY(h.find_first_not_of("0123456789abcdef") == std::string::npos);
  QCOMPARE(sdf::meshContentHash(test::sdfSphere(kCentre, 0.04f, 16, 32)), h);
  auto moved = a;
  moved.vertices[5].x() = std::nextafter(moved.vertices[5].x(), 1.0f);
  QVERIFY(sdf::meshContentHash(moved) != h);
  auto reordered = a;
  std::swap(reordered.faces[0], reordered.faces[1]);
  QVERIFY(sdf::meshContentHash(reordered) != h);
  // UVs and normals do not change the distances, so they do not change the key.
  auto withNormals = a;
  withNormals.normals.assign(a.vertices.size(), Eigen::Vector3f::UnitZ());
  QCOMPARE(sdf::meshContentHash(withNormals), h);
}

void TestSdfCache::secondCallLoadsTheFile() {
  test::TempDir dir("sdf-cache-load");
  const auto mesh = test::sdfSphere(kCentre, 0.04f, 48, 96);
  const auto o = options();
  const auto path = sdf::sdfCachePath(mesh, o, dir.path());
  QVERIFY(!std::filesystem::exists(path));
  QElapsedTimer t;
  t.start();
  const auto baked = sdf::loadOrBakeSdf(mesh, o, dir.path());
  const auto bakeMs = t.restart();
  QVERIFY(std::filesystem::exists(path));
  QCOMPARE(std::filesystem::file_size(path), kHeaderBytes + baked.values.size() * sizeof(float) + 8);
  QVERIFY(identical(baked, sdf::bakeSdf(mesh, o)));

  t.restart();
  const auto loaded = sdf::loadOrBakeSdf(mesh, o, dir.path());
  const auto loadMs = t.elapsed();
  QVERIFY(identical(loaded, baked));
  qInfo("bake %lld ms, load %lld ms", static_cast<long long>(bakeMs), static_cast<long long>(loadMs));

  // Proof that it reads the file: a value changed on disk (checksum resealed) comes back.
  auto bytes = readBytes(path);
  const float planted = 1234.5f;
  std::memcpy(bytes.data() + kHeaderBytes + 4 * 100, &planted, 4);
  resealChecksum(bytes);
  writeBytes(path, bytes);
  QCOMPARE(sdf::loadOrBakeSdf(mesh, o, dir.path()).values[100], planted);
}

void TestSdfCache::keyIncludesOptions() {
  test::TempDir dir("sdf-cache-key");
  const auto mesh = test::sdfCube(kCentre, 0.03f);
  auto o = options();
  const auto first = sdf::sdfCachePath(mesh, o, dir.path());
  o.band = 0.005;
  QVERIFY(sdf::sdfCachePath(mesh, o, dir.path()) != first);
  o = options();
  o.margin = 0.01;
  QVERIFY(sdf::sdfCachePath(mesh, o, dir.path()) != first);
  o = options();
  o.sign = sdf::BakeOptions::Sign::Unsigned;
  QVERIFY(sdf::sdfCachePath(mesh, o, dir.path()) != first);
  QVERIFY(!sdf::loadOrBakeSdf(mesh, o, dir.path()).is_signed);
  QVERIFY(!sdf::loadOrBakeSdf(mesh, o, dir.path()).is_signed);  // from the file this time
  QVERIFY(sdf::loadOrBakeSdf(mesh, options(), dir.path()).is_signed);
  o = options();
  o.threads = 1;  // the result does not depend on it, so neither does the key
  QCOMPARE(sdf::sdfCachePath(mesh, o, dir.path()), first);

  // A file for other options under this name (renamed by hand) is refused by its header.
  auto other = options();
  other.margin = 0.01;
  sdf::loadOrBakeSdf(mesh, other, dir.path());
  std::filesystem::rename(sdf::sdfCachePath(mesh, other, dir.path()), first);
  QVERIFY(identical(sdf::loadOrBakeSdf(mesh, options(), dir.path()), sdf::bakeSdf(mesh, options())));
}

void TestSdfCache::truncatedFileIsRebaked() {
  test::TempDir dir("sdf-cache-truncated");
  const auto mesh = test::sdfCube(kCentre, 0.03f);
  const auto o = options();
  const auto fresh = sdf::loadOrBakeSdf(mesh, o, dir.path());
  const auto path = sdf::sdfCachePath(mesh, o, dir.path());
  const auto size = std::filesystem::file_size(path);
  for (const std::uintmax_t keep : {std::uintmax_t{0}, std::uintmax_t{20}, kHeaderBytes, size / 2, size - 1}) {
    std::filesystem::resize_file(path, keep);
    QVERIFY(identical(sdf::loadOrBakeSdf(mesh, o, dir.path()), fresh));
    QCOMPARE(std::filesystem::file_size(path), size);  // and replaced by a whole one
  }
}

void TestSdfCache::corruptFileIsRebaked() {
  test::TempDir dir("sdf-cache-corrupt");
  const auto mesh = test::sdfCube(kCentre, 0.03f);
  const auto o = options();
  const auto fresh = sdf::loadOrBakeSdf(mesh, o, dir.path());
  const auto path = sdf::sdfCachePath(mesh, o, dir.path());
  const auto good = readBytes(path);
  // One flipped bit in the values, in the dims, in the magic: the checksum or header catches it.
  for (const std::size_t at : {kHeaderBytes + 40, std::size_t{96}, std::size_t{0}}) {
    auto bad = good;
    bad[at] = static_cast<char>(bad[at] ^ 0x10);
    writeBytes(path, bad);
    QVERIFY(identical(sdf::loadOrBakeSdf(mesh, o, dir.path()), fresh));
    QVERIFY(readBytes(path) == good);
  }
  // Dims that disagree with the value count, even with a valid checksum.
  auto wrongDims = good;
  const std::int32_t dimX = fresh.dims.x() + 1;
  std::memcpy(wrongDims.data() + 92, &dimX, 4);  // dims[0], see the layout in sdf_cache.cpp
  resealChecksum(wrongDims);
  writeBytes(path, wrongDims);
  QVERIFY(identical(sdf::loadOrBakeSdf(mesh, o, dir.path()), fresh));
  test::writeText(path, "not a cache file\n");
  QVERIFY(identical(sdf::loadOrBakeSdf(mesh, o, dir.path()), fresh));
}

void TestSdfCache::unwritableCacheStillBakes() {
  test::TempDir dir("sdf-cache-unwritable");
  const auto notADir = dir.path() / "file";
  test::writeText(notADir, "x");
  const auto mesh = test::sdfCube(kCentre, 0.03f);
  QVERIFY(identical(sdf::loadOrBakeSdf(mesh, options(), notADir), sdf::bakeSdf(mesh, options())));
}

QTEST_GUILESS_MAIN(TestSdfCache)
#include "test_sdf_cache.moc"
