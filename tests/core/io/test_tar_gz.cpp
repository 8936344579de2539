// tar.gz members: what Python's tarfile packs comes back byte for byte, and a header that lies
// about its member's size, or is no tar header at all, ends in a FormatError naming the archive,
// with memory that follows the bytes really there.
#include <QCryptographicHash>
#include <QtTest>

#include "io/format_error.h"
#include "io/tar_gz.h"
#include "test_support.h"

using namespace hocap;
using hocap::test::qs;

class TestTarGz : public QObject {
  Q_OBJECT
 private slots:
  void readsMembersOfTarfile();
  void readsDebianCgalArchive();
  void lyingHeadersRefused_data();
  void lyingHeadersRefused();
};

namespace {

// Writes ok.tar.gz (two members) and the hostile archives of lyingHeadersRefused into argv[1].
// Each hostile one is a real tar whose first header is patched, its checksum redone unless the
// case is the checksum itself.
const char* kArchives = R"(
import sys, io, gzip, tarfile
d = sys.argv[1]
def tar(members):
    b = io.BytesIO()
    with tarfile.open(fileobj=b, mode='w', format=tarfile.USTAR_FORMAT) as t:
        for name, data in members:
            info = tarfile.TarInfo(name); info.size = len(data); t.addfile(info, io.BytesIO(data))
    return bytearray(b.getvalue())
def rechecksum(h):
    h[148:156] = b' ' * 8
    h[148:156] = b'%06o\0 ' % sum(h[0:512])
def write(name, data):
    open(d + '/' + name, 'wb').write(gzip.compress(bytes(data)))
write('ok.tar.gz', tar([('data/cube.off', b'OFF\n8 6 0\n'), ('./data/bunny00.off', b'OFF\n' + b'1 2 3\n' * 1000)]))
def patched(size_field, fix_checksum=True, member='data/bunny00.off', data=b'OFF\n'):
    t = tar([(member, data)])
    t[124:136] = size_field
    if fix_checksum: rechecksum(t)
    return t
write('size_8gib.tar.gz', patched(b'77777777777\0'))                     # the member asked for claims 8 GiB
write('other_member_8gib.tar.gz', patched(b'77777777777\0', member='x'))  # one to skip claims 8 GiB
write('size_not_octal.tar.gz', patched(b'0000000001x\0'))
write('size_base256.tar.gz', patched(b'\x80' + b'\0' * 7 + b'\x01\0\0\0'))
write('size_past_end.tar.gz', patched(b'00000100000\0'))                 # 32 KiB claimed, 4 bytes there
write('size_past_ratio.tar.gz', patched(b'01000000000\0'))               # 128 MiB from ~100 bytes of gzip
write('bad_checksum.tar.gz', patched(b'00000000004\0', fix_checksum=False, data=b'OFF\n' + b'x' * 600))
open(d + '/not_gzip.tar.gz', 'wb').write(b'plain text, not gzip at all' * 40)
)";

}  // namespace

void TestTarGz::readsMembersOfTarfile() {
  test::TempDir dir("targz");
  const auto r = test::runPython(kArchives, {qs(dir.path())});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  const auto cube = io::readTarGzMember(dir.path() / "ok.tar.gz", "data/cube.off");
  QCOMPARE(std::string(reinterpret_cast<const char*>(cube.data()), cube.size()), std::string("OFF\n8 6 0\n"));
  QCOMPARE(io::readTarGzMember(dir.path() / "ok.tar.gz", "data/bunny00.off").size(), std::size_t{4 + 6 * 1000});
  try {
    io::readTarGzMember(dir.path() / "ok.tar.gz", "data/none.off");
    QFAIL("a missing member was found");
  } catch (const io::FormatError& e) {
    QVERIFY2(QString(e.what()).contains("ok.tar.gz") && QString(e.what()).contains("data/none.off"), e.what());
  }
}

// The archive the synthetic scenes take their real scans from (GNU tar, as Debian packs it):
// every header before the member passes the checks, and the bytes are tarfile's.
void TestTarGz::readsDebianCgalArchive() {
  const std::filesystem::path archive = "/usr/share/doc/libcgal-dev/data.tar.gz";
  if (!std::filesystem::exists(archive)) QSKIP("libcgal-dev's data.tar.gz is not installed");
  const auto r = test::runPython(R"(
import sys, tarfile, hashlib
with tarfile.open(sys.argv[1]) as t:
    print(hashlib.sha256(t.extractfile('data/meshes/ChineseDragon-10kv.off').read()).hexdigest())
)", {qs(archive)});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  const auto bytes = io::readTarGzMember(archive, "data/meshes/ChineseDragon-10kv.off");
  const QByteArray data(reinterpret_cast<const char*>(bytes.data()), static_cast<qsizetype>(bytes.size()));
  QCOMPARE(QString(QCryptographicHash::hash(data, QCryptographicHash::Sha256).toHex()), r.out.trimmed());
}

// Before, the size field was believed: 8 GiB were allocated (and zeroed) for the member asked
// for, a bad field parsed as whatever strtoull made of it, and any 512 bytes passed as a header.
void TestTarGz::lyingHeadersRefused_data() {
  QTest::addColumn<QString>("file");
  QTest::addColumn<QString>("words");
  QTest::newRow("member claims 8 GiB") << "size_8gib.tar.gz" << "claims 8589934591 bytes";
  QTest::newRow("skipped member claims 8 GiB") << "other_member_8gib.tar.gz" << "claims 8589934591 bytes";
  QTest::newRow("size not octal") << "size_not_octal.tar.gz" << "malformed size";
  QTest::newRow("size in base 256") << "size_base256.tar.gz" << "malformed size";
  QTest::newRow("size past the end") << "size_past_end.tar.gz" << "is truncated";
  QTest::newRow("size past deflate's ratio") << "size_past_ratio.tar.gz" << "claims 134217728 bytes";
  QTest::newRow("bad checksum") << "bad_checksum.tar.gz" << "damaged header";
  QTest::newRow("not gzip") << "not_gzip.tar.gz" << "not_gzip.tar.gz";
}

void TestTarGz::lyingHeadersRefused() {
  QFETCH(QString, file);
  QFETCH(QString, words);
  static test::TempDir dir("targz-hostile");
  if (!std::filesystem::exists(dir.path() / "ok.tar.gz")) {
    const auto r = test::runPython(kArchives, {qs(dir.path())});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  }
  try {
    const auto bytes = io::readTarGzMember(dir.path() / file.toStdString(), "data/bunny00.off");
    QFAIL(qPrintable("accepted with " + QString::number(bytes.size()) + " bytes"));
  } catch (const io::FormatError& e) {
    QVERIFY2(QString(e.what()).contains(file) && QString(e.what()).contains(words), e.what());
  }
}

QTEST_GUILESS_MAIN(TestTarGz)
#include "test_tar_gz.moc"
