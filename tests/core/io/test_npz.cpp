// npz: numpy's stored and deflated archives read; ours read by numpy; deterministic bytes.
#include <QtTest>

#include "io/format_error.h"
#include "io/npz.h"
#include "test_support.h"

using namespace hocap;
using hocap::test::runPython;

class TestNpz : public QObject {
  Q_OBJECT
 private slots:
  void readsSavezAndSavezCompressed();
  void numpyReadsOursBothCompressions();
  void sameArraysGiveSameBytes();
  void corruptArchiveNamesFile();
};

void TestNpz::readsSavezAndSavezCompressed() {
  test::TempDir dir("npz-read");
  const auto r = runPython(R"(
import sys, numpy as np
d = sys.argv[1]
arrs = dict(a=np.arange(6, dtype=np.float32).reshape(2, 3), b=np.array([7, -8], np.int64), names=np.array(['x', 'yz']))
np.savez(d + '/stored.npz', **arrs)
np.savez_compressed(d + '/deflated.npz', **arrs)
)", {QString::fromStdString(dir.path().string())});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  for (const char* name : {"stored.npz", "deflated.npz"}) {
    const auto z = io::readNpz(dir.path() / name);
    QCOMPARE(z.keys(), (std::vector<std::string>{"a", "b", "names"}));
    QCOMPARE(z.at("a").values<float>()[5], 5.0f);
    QCOMPARE(z.at("b").values<std::int64_t>()[1], std::int64_t{-8});
    QCOMPARE(z.at("names").strings()[1], std::string("yz"));
  }
  QVERIFY_THROWS_EXCEPTION(io::FormatError, io::readNpz(dir.path() / "stored.npz").at("nope", "stored.npz"));
}

void TestNpz::numpyReadsOursBothCompressions() {
  test::TempDir dir("npz-write");
  io::NpzArchive z;
  z.set("cam_K", io::NpyArray::from<float>({3, 3}, std::vector<float>{600, 0, 320, 0, 600, 240, 0, 0, 1}));
  z.set("seg_mask", io::NpyArray::from<std::uint8_t>({480, 640}, std::vector<std::uint8_t>(480 * 640, 5)));
  io::writeNpz(dir.path() / "d.npz", z, io::NpzCompression::Deflated);
  io::writeNpz(dir.path() / "s.npz", z, io::NpzCompression::Stored);
  QVERIFY(std::filesystem::file_size(dir.path() / "d.npz") < 20000);  // deflated for real
  QVERIFY(std::filesystem::file_size(dir.path() / "s.npz") > 480 * 640);
  const auto r = runPython(R"(
import sys, zipfile, numpy as np
for f in sys.argv[1:]:
  z = np.load(f)
  assert sorted(z.files) == ['cam_K', 'seg_mask'], z.files
  assert z['cam_K'].dtype == np.float32 and z['cam_K'][0, 2] == 320
  assert z['seg_mask'].shape == (480, 640) and (z['seg_mask'] == 5).all()
  zipfile.ZipFile(f).testzip()
print('ok')
)", {QString::fromStdString((dir.path() / "d.npz").string()), QString::fromStdString((dir.path() / "s.npz").string())});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
}

void TestNpz::sameArraysGiveSameBytes() {
  io::NpzArchive z;
  z.set("a", io::NpyArray::from<float>({2}, std::vector<float>{1, 2}));
  const auto first = io::serializeNpz(z, io::NpzCompression::Deflated);
  QTest::qWait(1100);  // a wall-clock timestamp would change within this second
  QCOMPARE(io::serializeNpz(z, io::NpzCompression::Deflated), first);
}

void TestNpz::corruptArchiveNamesFile() {
  test::TempDir dir("npz-bad");
  io::NpzArchive z;
  z.set("a", io::NpyArray::from<float>({1000}, std::vector<float>(1000, 1.f)));
  const auto path = dir.path() / "label_000004.npz";
  io::writeNpz(path, z);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
  try {
    io::readNpz(path);
    QFAIL("truncated npz accepted");
  } catch (const io::FormatError& e) {
    QVERIFY2(QString(e.what()).contains("label_000004.npz"), e.what());
  }
}

QTEST_GUILESS_MAIN(TestNpz)
#include "test_npz.moc"
