// npy: byte-identical to numpy.save, readable by numpy, and clear errors on bad files.
#include <QtTest>

#include "io/format_error.h"
#include "io/npy.h"
#include "test_support.h"

using namespace hocap;
using hocap::test::runPython;

class TestNpy : public QObject {
  Q_OBJECT
 private slots:
  void rewritesNumpyFilesByteForByte();
  void numpyReadsWhatWeWrite();
  void readsFortranOrder();
  void typedAccessChecksDType();
  void truncatedFileNamesFileAndSizes();
  void badMagicAndHeader();
  void headerOnlyReadChecksLength();
};

// numpy writes one file per dtype/shape case; each must come back identical from our writer.
void TestNpy::rewritesNumpyFilesByteForByte() {
  test::TempDir dir("npy-bytes");
  const auto r = runPython(R"(
import sys, numpy as np
d = sys.argv[1]
cases = {
  'f4': np.arange(24, dtype=np.float32).reshape(2, 3, 4) / 7,
  'f8': np.linspace(-1, 1, 10),
  'u1': np.arange(256, dtype=np.uint8).reshape(16, 16),
  'i8': np.array([[-1, 2**40], [3, -2**62]], dtype=np.int64),
  'b1': np.array([True, False, True]),
  'i4': np.arange(5, dtype=np.int32),
  'u2': np.array([0, 65535, 1000], dtype=np.uint16),
  'U': np.array(['fruit_snacks', 'mustard_bottle', 'é']),
  'scalar': np.float64(3.5),
  'empty': np.zeros((0, 7), np.float32),
  'big': np.zeros((2, 123456, 51), np.float32),
}
for k, a in cases.items():
  np.save('%s/%s.npy' % (d, k), a)
)", {QString::fromStdString(dir.path().string())});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  int checked = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    const auto original = io::readFileBytes(entry.path());
    const io::NpyArray a = io::readNpy(entry.path());
    const auto again = io::serializeNpy(a);
    QVERIFY2(again == original, qPrintable(QString::fromStdString(entry.path().filename().string())));
    ++checked;
  }
  QCOMPARE(checked, 11);
  const auto u = io::readNpy(dir.path() / "U.npy").strings();
  QCOMPARE(u.size(), std::size_t{3});
  QCOMPARE(QString::fromStdString(u[1]), QStringLiteral("mustard_bottle"));
  QCOMPARE(QString::fromStdString(u[2]), QString::fromUtf8("é"));
  const auto f = io::readNpy(dir.path() / "f4.npy").values<float>();
  QCOMPARE(f[23], 23.0f / 7.0f);
}

void TestNpy::numpyReadsWhatWeWrite() {
  test::TempDir dir("npy-write");
  std::vector<float> f(2 * 5 * 7);
  for (std::size_t i = 0; i < f.size(); ++i) f[i] = static_cast<float>(i) * 0.25f - 3.0f;
  io::writeNpy(dir.path() / "poses.npy", io::NpyArray::from<float>({2, 5, 7}, f));
  io::writeNpy(dir.path() / "inds.npy", io::NpyArray::from<std::int64_t>({3}, std::vector<std::int64_t>{0, 53, -1}));
  io::writeNpy(dir.path() / "mask.npy", io::NpyArray::from<std::uint8_t>({2, 2}, std::vector<std::uint8_t>{0, 1, 5, 6}));
  io::writeNpy(dir.path() / "names.npy", io::NpyArray::fromStrings({2}, {"hammer", "blue_spatula"}));
  io::writeNpy(dir.path() / "d.npy", io::NpyArray::from<double>({}, std::vector<double>{2.5}));
  const auto r = runPython(R"(
import sys, numpy as np
d = sys.argv[1]
p = np.load(d + '/poses.npy'); assert p.dtype == np.float32 and p.shape == (2, 5, 7), (p.dtype, p.shape)
assert np.array_equal(p.reshape(-1), np.arange(70, dtype=np.float32) * 0.25 - 3), p
i = np.load(d + '/inds.npy'); assert i.dtype == np.int64 and i.tolist() == [0, 53, -1]
m = np.load(d + '/mask.npy'); assert m.dtype == np.uint8 and m.tolist() == [[0, 1], [5, 6]]
n = np.load(d + '/names.npy'); assert n.dtype.kind == 'U' and n.tolist() == ['hammer', 'blue_spatula'], n
s = np.load(d + '/d.npy'); assert s.shape == () and s == 2.5
print('ok')
)", {QString::fromStdString(dir.path().string())});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  QCOMPARE(r.out.trimmed(), QStringLiteral("ok"));
}

void TestNpy::readsFortranOrder() {
  test::TempDir dir("npy-fortran");
  const auto r = runPython("import sys, numpy as np; np.save(sys.argv[1], np.asfortranarray(np.arange(12, dtype=np.float32).reshape(3, 4)))",
                           {QString::fromStdString((dir.path() / "f.npy").string())});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  const auto v = io::readNpy(dir.path() / "f.npy").values<float>();
  for (int i = 0; i < 12; ++i) QCOMPARE(v[static_cast<std::size_t>(i)], static_cast<float>(i));  // C order
}

void TestNpy::typedAccessChecksDType() {
  const auto a = io::NpyArray::from<double>({2}, std::vector<double>{1, 2});
  QVERIFY_THROWS_EXCEPTION(std::invalid_argument, a.values<float>());
  QCOMPARE(a.asDoubles()[1], 2.0);
  QCOMPARE(QString::fromStdString(a.dtypeString()), QStringLiteral("f8"));
}

void TestNpy::truncatedFileNamesFileAndSizes() {
  test::TempDir dir("npy-trunc");
  const auto path = dir.path() / "poses_o.npy";
  io::writeNpy(path, io::NpyArray::from<float>({4, 10, 7}, std::vector<float>(280, 1.f)));
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 100);
  try {
    io::readNpy(path);
    QFAIL("truncated file was accepted");
  } catch (const io::FormatError& e) {
    const QString what = e.what();
    QVERIFY2(what.contains("poses_o.npy") && what.contains("truncated") && what.contains("1120"), qPrintable(what));
  }
}

void TestNpy::badMagicAndHeader() {
  test::TempDir dir("npy-bad");
  test::writeText(dir.path() / "a.npy", "this is not numpy at all");
  QVERIFY_THROWS_EXCEPTION(io::FormatError, io::readNpy(dir.path() / "a.npy"));
  auto bytes = io::serializeNpy(io::NpyArray::from<float>({3}, std::vector<float>{1, 2, 3}));
  std::string s(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  s.replace(s.find("<f4"), 3, "<c8");  // complex: not supported, must be refused clearly
  test::writeText(dir.path() / "c.npy", s);
  try {
    io::readNpy(dir.path() / "c.npy");
    QFAIL("complex dtype accepted");
  } catch (const io::FormatError& e) {
    QVERIFY2(QString(e.what()).contains("c8"), e.what());
  }
  QVERIFY_THROWS_EXCEPTION(io::FormatError, io::readNpy(dir.path() / "missing.npy"));
}

void TestNpy::headerOnlyReadChecksLength() {
  test::TempDir dir("npy-header");
  const auto path = dir.path() / "m.npy";
  io::writeNpy(path, io::NpyArray::from<float>({2, 3, 51}, std::vector<float>(306, 0.f)));
  const auto h = io::readNpyHeader(path);
  QCOMPARE(h.shape, (std::vector<std::size_t>{2, 3, 51}));
  QVERIFY(h.dtype == io::DType::Float32);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 4);
  QVERIFY_THROWS_EXCEPTION(io::FormatError, io::readNpyHeader(path));
}

QTEST_GUILESS_MAIN(TestNpy)
#include "test_npy.moc"
