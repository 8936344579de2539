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
  void lyingDirectoryRefused_data();
  void lyingDirectoryRefused();
};

namespace {

// Writes the hostile archives of lyingDirectoryRefused into argv[1]: each a real npz whose zip
// directory (local and central headers alike, so that libzip's consistency check passes) lies.
const char* kHostileNpz = R"(
import sys, io, struct, zipfile, numpy as np
d = sys.argv[1]
def npy(a):
    b = io.BytesIO(); np.save(b, a); return b.getvalue()
def patch(data, local_off, central_off, value):
    out = bytearray(data); p = 0
    while True:
        p = out.find(b'PK\x03\x04', p)
        if p < 0: break
        struct.pack_into('<I', out, p + local_off, value); p += 4
    p = 0
    while True:
        p = out.find(b'PK\x01\x02', p)
        if p < 0: break
        struct.pack_into('<I', out, p + central_off, value); p += 4
    return bytes(out)
def archive(method=zipfile.ZIP_DEFLATED, members=1, payload=np.zeros(1000, np.uint8)):
    b = io.BytesIO()
    with zipfile.ZipFile(b, 'w', method) as z:
        for i in range(members): z.writestr('a%d.npy' % i, npy(payload))
    return b.getvalue()
open(d + '/inflated_size_lie.npz', 'wb').write(patch(archive(), 22, 24, 100000000))
open(d + '/compressed_size_lie.npz', 'wb').write(patch(archive(), 18, 20, 0x7fff0000))
open(d + '/shorter_claim.npz', 'wb').write(patch(archive(), 22, 24, 200))
open(d + '/bzip2_member.npz', 'wb').write(archive(zipfile.ZIP_BZIP2))
open(d + '/too_many_members.npz', 'wb').write(archive(zipfile.ZIP_STORED, 4097, np.zeros(1, np.uint8)))
)";

}  // namespace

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

// The member sizes in a zip directory are claims of the file: a claim that no archive of this
// size can inflate to is refused before anything is allocated (before, the claimed size was
// allocated as is), and a member that inflates to more or less than its claim is corrupt.
void TestNpz::lyingDirectoryRefused_data() {
  QTest::addColumn<QString>("file");
  QTest::addColumn<QString>("words");
  QTest::newRow("inflated size 100 MB in a tiny archive") << "inflated_size_lie.npz" << "claims 100000000 bytes";
  QTest::newRow("compressed size past the archive") << "compressed_size_lie.npz" << "npz";  // libzip's own check
  QTest::newRow("member longer than its claim") << "shorter_claim.npz" << "npz member 'a0.npy'";
  QTest::newRow("bzip2 member") << "bzip2_member.npz" << "only stored or deflated";
  QTest::newRow("4097 members") << "too_many_members.npz" << "4097 members";
}

void TestNpz::lyingDirectoryRefused() {
  QFETCH(QString, file);
  QFETCH(QString, words);
  static test::TempDir dir("npz-hostile");
  if (!std::filesystem::exists(dir.path() / "bzip2_member.npz")) {
    const auto r = runPython(kHostileNpz, {QString::fromStdString(dir.path().string())});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  }
  try {
    const auto z = io::readNpz(dir.path() / file.toStdString());
    QFAIL(qPrintable("accepted with " + QString::number(z.entries().size()) + " members"));
  } catch (const io::FormatError& e) {
    QVERIFY2(QString(e.what()).contains(file) && QString(e.what()).contains(words), e.what());
  }
}

QTEST_GUILESS_MAIN(TestNpz)
#include "test_npz.moc"
