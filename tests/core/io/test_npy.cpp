// npy: byte-identical to numpy.save, readable by numpy, and clear errors on bad files.
#include <QtTest>
#include <cstring>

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
  void hostileDTypesAndShapesRefused_data();
  void hostileDTypesAndShapesRefused();
  void accessorsRefuseInconsistentArrays();
};

namespace {

// A version 1.0 npy file with `dict` as its header and `data` after it, as a hostile tool would
// write it: nothing in it is checked.
std::vector<std::byte> craftedNpy(const std::string& dict, std::size_t dataBytes = 0) {
  std::string header = dict;
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string file = std::string("\x93NUMPY\x01\x00", 8);
  file += static_cast<char>(header.size() & 0xFF);
  file += static_cast<char>(header.size() >> 8);
  file += header;
  file.append(dataBytes, '\0');
  std::vector<std::byte> out(file.size());
  std::memcpy(out.data(), file.data(), file.size());
  return out;
}

}  // namespace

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

// Headers whose sizes wrap around or pass numpy's own limits. Each must be refused by parseNpy
// and by the header-only read, naming the file; before, '<U2305843009213693952' of 2 items
// "needed" 0 bytes, parsed, and strings() then read 2^64 bytes from an empty buffer (SIGSEGV).
void TestNpy::hostileDTypesAndShapesRefused_data() {
  QTest::addColumn<QString>("dict");
  QTest::addColumn<QString>("words");
  QTest::newRow("U count times items wraps to 0")
      << "{'descr': '<U2305843009213693952', 'fortran_order': False, 'shape': (2,), }" << "larger than numpy allows";
  QTest::newRow("U items times count wraps")
      << "{'descr': '<U536870911', 'fortran_order': False, 'shape': (17179869184,), }" << "too large";
  QTest::newRow("U count times 4 wraps to 0")
      << "{'descr': '<U4611686018427387904', 'fortran_order': False, 'shape': (3,), }" << "larger than numpy allows";
  QTest::newRow("U0") << "{'descr': '<U0', 'fortran_order': False, 'shape': (1000000000000,), }" << "item size 0";
  QTest::newRow("f8 shape times 8 wraps") << "{'descr': '<f8', 'fortran_order': False, 'shape': (2305843009213693952, 4), }"
                                          << "too large";
  QTest::newRow("shape product wraps") << "{'descr': '|u1', 'fortran_order': True, 'shape': (4294967296, 4294967296, 2), }"
                                       << "too large";
  QTest::newRow("65 dimensions")
      << "{'descr': '|u1', 'fortran_order': False, 'shape': (" + QString("1, ").repeated(65) + "), }" << "more than 64 dimensions";
}

void TestNpy::hostileDTypesAndShapesRefused() {
  QFETCH(QString, dict);
  QFETCH(QString, words);
  const auto bytes = craftedNpy(dict.toStdString());
  try {
    const io::NpyArray a = io::parseNpy(bytes, "obj_class_names.npy");
    QFAIL(qPrintable("accepted as " + QString::fromStdString(a.dtypeString() + " " + a.shapeString())));
  } catch (const io::FormatError& e) {
    QVERIFY2(QString(e.what()).contains("obj_class_names.npy") && QString(e.what()).contains(words), e.what());
  }
  test::TempDir dir("npy-hostile");
  const auto path = dir.path() / "hostile.npy";
  test::writeText(path, std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  QVERIFY_THROWS_EXCEPTION(io::FormatError, io::readNpyHeader(path));
  QVERIFY_THROWS_EXCEPTION(io::FormatError, io::readNpy(path));
  QVERIFY_THROWS_EXCEPTION(io::FormatError, io::readNpy(dir.path()));  // a folder is no file either
}

// Arrays made by hand (or by a reader with a bug) whose bytes do not match their shape: every
// accessor refuses them instead of reading past `data`.
void TestNpy::accessorsRefuseInconsistentArrays() {
  const io::NpyArray noChars{io::DType::Unicode, 0, {1000000}, {}};
  QVERIFY_THROWS_EXCEPTION(std::invalid_argument, noChars.strings());
  const io::NpyArray shortData{io::DType::Float32, 4, {3}, std::vector<std::byte>(4)};
  QVERIFY_THROWS_EXCEPTION(std::invalid_argument, shortData.values<float>());
  QVERIFY_THROWS_EXCEPTION(std::invalid_argument, shortData.asDoubles());
  const io::NpyArray wrongItem{io::DType::Float64, 4, {2}, std::vector<std::byte>(8)};
  QVERIFY_THROWS_EXCEPTION(std::invalid_argument, wrongItem.asDoubles());
  const io::NpyArray wraps{io::DType::UInt8, 1, {std::size_t{1} << 32, std::size_t{1} << 32}, {}};
  QVERIFY_THROWS_EXCEPTION(std::length_error, wraps.size());
  QVERIFY_THROWS_EXCEPTION(std::length_error, wraps.asDoubles());
  // An empty array with a huge axis is fine: zero items need zero bytes.
  const auto empty = io::parseNpy(craftedNpy("{'descr': '<f4', 'fortran_order': True, 'shape': (0, 18446744073709551615), }"), "e.npy");
  QCOMPARE(empty.size(), std::size_t{0});
  QVERIFY(empty.values<float>().empty());
}

QTEST_GUILESS_MAIN(TestNpy)
#include "test_npy.moc"
