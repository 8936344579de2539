// pickle: what Python writes at every protocol comes back as the same values, Python 2 strings
// as latin1, numpy/scipy/chumpy objects as arrays, nothing is ever called, and damaged input
// only ever gives a FormatError naming the file.
#include <QElapsedTimer>
#include <QtTest>

#include "io/format_error.h"
#include "io/pickle.h"
#include "test_support.h"

using namespace hocap;
using hocap::test::runPython;
using Kind = io::PickleValue::Kind;
using namespace std::string_literals;

class TestPickle : public QObject {
  Q_OBJECT
 private slots:
  void readsEveryProtocol();
  void python2StringsAreLatin1();
  void chumpyWrappersGiveTheirArray();
  void sparseMatricesBecomeDense();
  void unknownGlobalsAreNeverCalled();
  void memoSharesValuesAndAllowsCycles();
  void damagedInputOnlyGivesFormatError();
  void itemsizeZeroWithHugeShapeIsOpaque();
  void setItemsIsLinear();
  void memoisedCopiesAreBounded();
  void hugeSparseShapeRefusedBeforeAllocating();
};

namespace {

QString pathArg(const std::filesystem::path& p) { return QString::fromStdString(p.string()); }

const io::PickleValue& at(const io::PickleValue& dict, const char* key) {
  const io::PickleValue* v = dict.find(key);
  if (!v) throw std::runtime_error(std::string("no key ") + key);
  return *v;
}

// Python 2's cPickle at protocol 2 wrote str as SHORT_BINSTRING/BINSTRING; this is that, in Python 3.
const char* kPy2Pickler = R"(
import pickle, struct
class Py2Pickler(pickle._Pickler):
    dispatch = pickle._Pickler.dispatch.copy()
    def _binstring(self, raw, obj):
        if len(raw) < 256: self.write(pickle.SHORT_BINSTRING + bytes([len(raw)]) + raw)
        else: self.write(pickle.BINSTRING + struct.pack('<i', len(raw)) + raw)
        self.memoize(obj)
    def save_b(self, obj): self._binstring(obj, obj)
    def save_s(self, obj):
        if obj.isascii(): self._binstring(obj.encode('ascii'), obj)
        else: pickle._Pickler.save_str(self, obj)
    dispatch[bytes] = save_b
    dispatch[str] = save_s
)";

// Opcode streams written by hand (protocol 2), as a hostile tool would write them.
std::string le(std::uint64_t v, int bytes) {
  std::string out;
  for (int i = 0; i < bytes; ++i) out += static_cast<char>((v >> (8 * i)) & 0xFF);
  return out;
}
std::string opLong(std::uint64_t v) { return "\x8a\x08" + le(v, 8); }                  // LONG1 of 8 bytes
std::string opText(const std::string& s) { return "X" + le(s.size(), 4) + s; }           // BINUNICODE
std::string opBytes(const std::string& s) { return "B" + le(s.size(), 4) + s; }          // BINBYTES
std::string opGlobal(const std::string& module, const std::string& name) { return "c" + module + "\n" + name + "\n"; }

// numpy's pickle of an ndarray: _reconstruct(ndarray, (0,), b'b') then BUILD with
// (1, shape, dtype(code) with elsize in its state, fortran, data).
std::string opNdarray(const std::string& code, const std::vector<std::uint64_t>& shape, bool fortran, const std::string& data,
                      std::uint64_t elsize) {
  std::string s = opGlobal("numpy.core.multiarray", "_reconstruct") + opGlobal("numpy", "ndarray") + "K\x00\x85"s + "C\x01" "b\x87R";
  s += "(K\x01(";
  for (auto d : shape) s += opLong(d);
  s += "t";
  s += opGlobal("numpy", "dtype") + "(" + opText(code) + "\x89\x88tR";
  s += "(K\x03" + opText("<") + "NNN" + opLong(elsize) + "K\x04K\x08tb";
  s += fortran ? "\x88" : "\x89";
  s += opBytes(data) + "tb";
  return s;
}

std::span<const std::byte> bytesOf(const std::string& s) { return std::as_bytes(std::span(s)); }

}  // namespace

// One object with every kind of value, pickled at protocols 0 to 5 by Python 3.
void TestPickle::readsEveryProtocol() {
  test::TempDir dir("pickle-protocols");
  const auto r = runPython(R"(
import sys, pickle, numpy as np
shared = [1, 2]
obj = {
  'none': None, 't': True, 'f': False, 'small': 7, 'neg': -3, 'mid': 300, 'i32': -70000,
  'big': 2**40, 'min': -2**63, 'max': 2**63 - 1, 'half': 3.25, 'tiny': -1.5e-300,
  'text': 'h\u00e9llo \u4e16', 'bytes': b'\x00\xff\x80ab\n', 'tuple': (1, 'a', None), 'list': [1, [2, 3]],
  'set': {5}, 'shared': shared, 'shared2': shared,
  'f4': (np.arange(6, dtype=np.float32) / 4).reshape(2, 3),
  'fortran': np.asfortranarray(np.arange(24.).reshape(2, 3, 4)),
  'i8': np.array([-1, 2**40, -2**62], dtype=np.int64), 'u1': np.arange(250, 256, dtype=np.uint8),
  'u4': np.array([4294967295, 0], dtype=np.uint32), 'b1': np.array([True, False, True]),
  'U': np.array(['ab', '\u00e9t\u00e9']), 'be': np.arange(5, dtype='>f8') - 2, 'zero_d': np.array(2.5),
  'empty': np.zeros((0, 3)), 'npscalar': np.float64(1.25), 'objarr': np.array([1, 'a'], dtype=object),
}
for proto in range(6):
  with open('%s/p%d.pkl' % (sys.argv[1], proto), 'wb') as f:
    pickle.dump(obj, f, protocol=proto)
)", {pathArg(dir.path())});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));

  for (int proto = 0; proto <= 5; ++proto) {
    const QString where = QStringLiteral("protocol %1").arg(proto);
    const auto doc = io::readPickle(dir.path() / ("p" + std::to_string(proto) + ".pkl"));
    const auto& d = doc.root();
    QVERIFY2(d.kind == Kind::Dict, qPrintable(where));
    QCOMPARE(d.entries.size(), std::size_t{31});
    QVERIFY(at(d, "none").kind == Kind::None);
    QVERIFY(at(d, "t").kind == Kind::Bool && at(d, "t").boolean);
    QVERIFY(at(d, "f").kind == Kind::Bool && !at(d, "f").boolean);
    QCOMPARE(at(d, "small").integer, std::int64_t{7});
    QCOMPARE(at(d, "neg").integer, std::int64_t{-3});
    QCOMPARE(at(d, "mid").integer, std::int64_t{300});
    QCOMPARE(at(d, "i32").integer, std::int64_t{-70000});
    QCOMPARE(at(d, "big").integer, std::int64_t{1} << 40);
    QCOMPARE(at(d, "min").integer, std::numeric_limits<std::int64_t>::min());
    QCOMPARE(at(d, "max").integer, std::numeric_limits<std::int64_t>::max());
    QCOMPARE(at(d, "half").real, 3.25);
    QCOMPARE(at(d, "tiny").real, -1.5e-300);
    QVERIFY(at(d, "text").kind == Kind::String);
    QCOMPARE(QString::fromStdString(at(d, "text").text()), QString::fromUtf8("h\u00e9llo \u4e16"));
    QVERIFY2(at(d, "bytes").kind == Kind::Bytes && !at(d, "bytes").latin1, qPrintable(where));
    QCOMPARE(at(d, "bytes").bytes, std::string("\x00\xff\x80" "ab\n", 6));
    const auto& tup = at(d, "tuple");
    QVERIFY(tup.kind == Kind::Tuple && tup.items.size() == 3);
    QCOMPARE(tup.items[0]->integer, std::int64_t{1});
    QCOMPARE(QString::fromStdString(tup.items[1]->text()), QStringLiteral("a"));
    QVERIFY(tup.items[2]->kind == Kind::None);
    const auto& lst = at(d, "list");
    QVERIFY(lst.kind == Kind::List && lst.items.size() == 2 && lst.items[1]->items.size() == 2);
    QCOMPARE(lst.items[1]->items[1]->integer, std::int64_t{3});
    QVERIFY(at(d, "set").kind == Kind::Set && at(d, "set").items.size() == 1);
    QVERIFY2(d.find("shared") == d.find("shared2"), qPrintable(where));  // one value through the memo

    const auto& f4 = io::pickleArray(at(d, "f4"), doc.source(), "f4");
    QVERIFY(f4.dtype == io::DType::Float32 && f4.shape == (std::vector<std::size_t>{2, 3}));
    QCOMPARE(f4.values<float>()[5], 1.25f);
    const auto fo = io::pickleArray(at(d, "fortran"), doc.source(), "fortran").values<double>();
    QCOMPARE(fo.size(), std::size_t{24});
    for (std::size_t i = 0; i < fo.size(); ++i) QCOMPARE(fo[i], static_cast<double>(i));  // C order
    QCOMPARE(io::pickleArray(at(d, "i8"), doc.source(), "i8").values<std::int64_t>()[2], -(std::int64_t{1} << 62));
    QCOMPARE(io::pickleArray(at(d, "u1"), doc.source(), "u1").values<std::uint8_t>()[5], std::uint8_t{255});
    QCOMPARE(io::pickleArray(at(d, "u4"), doc.source(), "u4").values<std::uint32_t>()[0], 4294967295u);
    const auto& b1 = io::pickleArray(at(d, "b1"), doc.source(), "b1");
    QVERIFY(b1.dtype == io::DType::Bool);
    QVERIFY(b1.asDoubles() == (std::vector<double>{1, 0, 1}));
    const auto u = io::pickleArray(at(d, "U"), doc.source(), "U").strings();
    QCOMPARE(QString::fromStdString(u[1]), QString::fromUtf8("\u00e9t\u00e9"));
    const auto be = io::pickleArray(at(d, "be"), doc.source(), "be").values<double>();  // swapped to little-endian
    QCOMPARE(be[0], -2.0);
    QCOMPARE(be[4], 2.0);
    const auto& z = io::pickleArray(at(d, "zero_d"), doc.source(), "zero_d");
    QVERIFY(z.shape.empty());
    QCOMPARE(z.values<double>()[0], 2.5);
    QCOMPARE(io::pickleArray(at(d, "empty"), doc.source(), "empty").shapeString(), std::string("(0, 3)"));
    QCOMPARE(io::pickleArray(at(d, "npscalar"), doc.source(), "npscalar").values<double>()[0], 1.25);
    // An object array is kept, opaque; asking for it as numbers says why not.
    try {
      io::pickleArray(at(d, "objarr"), doc.source(), "objarr");
      QFAIL("an object array was accepted as numbers");
    } catch (const io::FormatError& e) {
      QVERIFY2(QString(e.what()).contains("objarr") && QString(e.what()).contains("p" + QString::number(proto) + ".pkl"), e.what());
    }
  }
}

// Python 2 str (keys, bytes of array data) are read as latin1, as manopth loads with encoding='latin1'.
void TestPickle::python2StringsAreLatin1() {
  test::TempDir dir("pickle-py2");
  const auto r = runPython(QString(kPy2Pickler) + R"(
import sys, io, numpy as np
d = sys.argv[1]
# Hand-made Python 2 bytes: {'caf\xe9': 'x'}; Python must agree it is what we think.
raw = b'\x80\x02}q\x00U\x04caf\xe9q\x01U\x01xs.'
assert pickle.loads(raw, encoding='latin1') == {'caf\u00e9': 'x'}
open(d + '/handmade.pkl', 'wb').write(raw)
with open(d + '/arrays.pkl', 'wb') as f:
  Py2Pickler(f, protocol=2).dump({'a': np.arange(300.).reshape(100, 3), 'name': 'lrotmin', 'u': '\u00fc'})
# The data of a 300-element float array is a BINSTRING, as in Python 2 files.
assert b'T\x60\x09\x00\x00' in open(d + '/arrays.pkl', 'rb').read()
)", {pathArg(dir.path())});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));

  const auto hand = io::readPickle(dir.path() / "handmade.pkl");
  QCOMPARE(hand.root().entries.size(), std::size_t{1});
  const auto* key = hand.root().entries[0].first;
  QVERIFY(key->kind == Kind::Bytes && key->latin1 && key->isText());
  QCOMPARE(key->bytes, std::string("caf\xe9"));
  QCOMPARE(QString::fromStdString(key->text()), QString::fromUtf8("caf\u00e9"));
  QVERIFY(hand.root().find("caf\u00e9") != nullptr);
  QCOMPARE(QString::fromStdString(hand.root().find("caf\u00e9")->text()), QStringLiteral("x"));

  const auto arrays = io::readPickle(dir.path() / "arrays.pkl");
  const auto a = io::pickleArray(at(arrays.root(), "a"), arrays.source(), "a").values<double>();
  QCOMPARE(a.size(), std::size_t{300});
  QCOMPARE(a[299], 299.0);
  QCOMPARE(QString::fromStdString(at(arrays.root(), "name").text()), QStringLiteral("lrotmin"));
  QCOMPARE(QString::fromStdString(at(arrays.root(), "u").text()), QString::fromUtf8("\u00fc"));
}

// chumpy's Ch keeps its array in __dict__['x']; wrapper ops such as reordering.Select keep
// another Ch under 'a'. A stand-in chumpy package is made on sys.path to pickle them.
void TestPickle::chumpyWrappersGiveTheirArray() {
  test::TempDir dir("pickle-chumpy");
  const auto r = runPython(R"(
import sys, os, pickle, numpy as np
d = sys.argv[1]
os.makedirs(d + '/mods/chumpy')
open(d + '/mods/chumpy/__init__.py', 'w').write('')
open(d + '/mods/chumpy/ch.py', 'w').write('''
import numpy as np
class Ch(object):
    def __init__(self, x):
        self.x = np.asarray(x, np.float64); self._dirty_vars = set(); self._itr = None
        self._parents = {}; self._cache = {}
    def __getstate__(self):
        s = dict(self.__dict__); del s['_parents']; del s['_cache']; return s
class Empty(object):
    pass
''')
open(d + '/mods/chumpy/reordering.py', 'w').write('''
from chumpy.ch import Ch
class Select(object):
    def __init__(self, a, idxs): self.a = a; self.idxs = idxs
''')
open(d + '/mods/chumpy/ch_ops.py', 'w').write('''
class add(object):
    def __init__(self, a, b): self.a = a; self.b = b
''')
open(d + '/mods/other.py', 'w').write('''
class Holder(object):
    def __init__(self, x): self.x = x
''')
sys.path.insert(0, d + '/mods')
from chumpy.ch import Ch, Empty
from chumpy.reordering import Select
from chumpy.ch_ops import add
from other import Holder
import numpy as np
obj = {'ch': Ch(np.arange(6.).reshape(2, 3)), 'sel': Select(Ch(np.ones(4) * 7), np.arange(2)),
       'holder': Holder(np.zeros(3)), 'empty': Empty(), 'sum': add(Ch(np.ones(2)), Ch(np.ones(2)))}
with open(d + '/ch.pkl', 'wb') as f:
  pickle.dump(obj, f, protocol=2)
)", {pathArg(dir.path())});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));

  const auto doc = io::readPickle(dir.path() / "ch.pkl");
  const auto& d = doc.root();
  QCOMPARE(QString::fromStdString(at(d, "ch").qualifiedName()), QStringLiteral("chumpy.ch.Ch"));
  const auto& ch = io::pickleArray(at(d, "ch"), doc.source(), "ch");
  QCOMPARE(ch.shapeString(), std::string("(2, 3)"));
  QCOMPARE(ch.values<double>()[5], 5.0);
  QCOMPARE(io::pickleArray(at(d, "sel"), doc.source(), "sel").values<double>()[3], 7.0);
  // Not chumpy: an 'x' in its state is not taken as an array.
  try {
    io::pickleArray(at(d, "holder"), doc.source(), "holder");
    QFAIL("a non-chumpy object was taken for an array");
  } catch (const io::FormatError& e) {
    QVERIFY2(QString(e.what()).contains("other.Holder") && QString(e.what()).contains("ch.pkl"), e.what());
  }
  // A computed Ch (a + b) is not its first operand.
  try {
    io::pickleArray(at(d, "sum"), doc.source(), "sum");
    QFAIL("a chumpy sum was taken for its first operand");
  } catch (const io::FormatError& e) {
    QVERIFY2(QString(e.what()).contains("'sum'") && QString(e.what()).contains("several arrays"), e.what());
  }
  try {
    io::pickleArray(at(d, "empty"), doc.source(), "empty");
    QFAIL("a chumpy object without an array was accepted");
  } catch (const io::FormatError& e) {
    QVERIFY2(QString(e.what()).contains("'empty'") && QString(e.what()).contains("chumpy"), e.what());
  }
}

// csc (MANO's J_regressor) and csr become dense as scipy's toarray(); old scipy's 'shape' key too.
void TestPickle::sparseMatricesBecomeDense() {
  test::TempDir dir("pickle-sparse");
  const auto r = runPython(QString(kPy2Pickler) + R"(
import sys, numpy as np, scipy.sparse as sp
d = sys.argv[1]
rng = np.random.default_rng(3)
a = rng.normal(size=(7, 11)) * (rng.uniform(size=(7, 11)) < 0.3)
# Duplicate entries add up in toarray().
dup = sp.csc_matrix((np.array([1., 2., 4.]), np.array([1, 1, 0]), np.array([0, 2, 3])), shape=(3, 2))
old = sp.csc_matrix(a)
old.__dict__['shape'] = old.__dict__.pop('_shape')  # the key older scipy versions wrote
obj = {'csc': sp.csc_matrix(a), 'csr': sp.csr_matrix(a), 'dup': dup, 'old': old, 'dense': a}
with open(d + '/sp.pkl', 'wb') as f:
  Py2Pickler(f, protocol=2).dump(obj)
np.save(d + '/a.npy', a)
np.save(d + '/dup.npy', dup.toarray())
)", {pathArg(dir.path())});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  const auto doc = io::readPickle(dir.path() / "sp.pkl");
  const auto expected = io::readNpy(dir.path() / "a.npy").values<double>();
  for (const char* key : {"csc", "csr", "old", "dense"}) {
    const auto m = io::pickleDenseMatrix(at(doc.root(), key), doc.source(), key);
    QCOMPARE(m.shapeString(), std::string("(7, 11)"));
    QVERIFY2(m.values<double>() == expected, key);
  }
  QVERIFY(io::pickleDenseMatrix(at(doc.root(), "dup"), doc.source(), "dup").values<double>() ==
          io::readNpy(dir.path() / "dup.npy").values<double>());
}

// A pickle that would run os.system when Python loads it is only read: nothing runs.
void TestPickle::unknownGlobalsAreNeverCalled() {
  test::TempDir dir("pickle-evil");
  const auto marker = dir.path() / "pwned";
  const auto r = runPython(R"(
import sys, os, pickle
class Evil(object):
    def __reduce__(self):
        return (os.system, ('touch ' + sys.argv[2],))
with open(sys.argv[1] + '/evil.pkl', 'wb') as f:
    pickle.dump({'v_template': Evil()}, f, protocol=2)
)", {pathArg(dir.path()), pathArg(marker)});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  const auto doc = io::readPickle(dir.path() / "evil.pkl");
  QVERIFY(!std::filesystem::exists(marker));
  const auto& v = at(doc.root(), "v_template");
  QVERIFY(v.kind == Kind::Object);
  QCOMPARE(QString::fromStdString(v.name), QStringLiteral("system"));
  QVERIFY(v.args && v.args->items.size() == 1);
  QVERIFY_THROWS_EXCEPTION(io::FormatError, io::pickleArray(v, doc.source(), "v_template"));
}

void TestPickle::memoSharesValuesAndAllowsCycles() {
  test::TempDir dir("pickle-memo");
  const auto r = runPython(R"(
import sys, pickle
a = [1]
a.append(a)
d = {'self': a}
d['d'] = d
open(sys.argv[1] + '/cyc.pkl', 'wb').write(pickle.dumps(d, protocol=2))
)", {pathArg(dir.path())});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  const auto doc = io::readPickle(dir.path() / "cyc.pkl");
  const auto& a = at(doc.root(), "self");
  QCOMPARE(a.items.size(), std::size_t{2});
  QVERIFY(a.items[1] == &a);
  QVERIFY(doc.root().find("d") == &doc.root());
}

// Every prefix, and every single-byte change, of a real pickle parses or throws FormatError
// naming the file; nothing else (no crash, no other exception).
void TestPickle::damagedInputOnlyGivesFormatError() {
  test::TempDir dir("pickle-damage");
  const auto r = runPython(R"(
import sys, pickle, numpy as np, scipy.sparse as sp
obj = {'a': np.arange(12.).reshape(3, 4), 'i': [1, -2, 2**40, 'x', (None, True)],
       'f': np.asfortranarray(np.ones((2, 3), np.float32)), 's': sp.csc_matrix(np.eye(3))}
open(sys.argv[1] + '/ok.pkl', 'wb').write(pickle.dumps(obj, protocol=2))
)", {pathArg(dir.path())});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  const auto bytes = io::readFileBytes(dir.path() / "ok.pkl");
  const std::filesystem::path name = "damaged.pkl";
  auto parseOrFormatError = [&](std::span<const std::byte> b) -> bool {
    try {
      io::parsePickle(b, name);
      return true;
    } catch (const io::FormatError& e) {
      if (!QString(e.what()).contains("damaged.pkl")) throw std::runtime_error("error without the file name");
      return false;
    }
  };
  for (std::size_t n = 0; n < bytes.size(); ++n)
    QVERIFY2(!parseOrFormatError(std::span(bytes).first(n)), qPrintable(QStringLiteral("prefix %1 parsed").arg(n)));
  QVERIFY(parseOrFormatError(bytes));
  int failures = 0;
  for (std::size_t i = 0; i < bytes.size(); ++i)
    for (int x : {0x00, 0xff, 0x5a, 0x80}) {
      auto copy = bytes;
      copy[i] = static_cast<std::byte>(x);
      if (!parseOrFormatError(copy)) ++failures;
    }
  QVERIFY(failures > 0);

  test::writeText(dir.path() / "text.pkl", "this is not a pickle");
  try {
    io::readPickle(dir.path() / "text.pkl");
    QFAIL("text accepted as a pickle");
  } catch (const io::FormatError& e) {
    QVERIFY2(QString(e.what()).contains("text.pkl"), e.what());
  }
  const std::string future = "\x80\x07N.";
  try {
    io::parsePickle(std::as_bytes(std::span(future)), "future.pkl");
    QFAIL("protocol 7 accepted");
  } catch (const io::FormatError& e) {
    QVERIFY2(QString(e.what()).contains("protocol 7"), e.what());
  }
}

// dtype('U0') has item size 0: every shape "needs" 0 bytes, so a Fortran-order array of shape
// (2^31, 2^31) and no data passed the size check and was reordered item by item, 2^62 times.
// Such an array is left opaque (as numpy's other unread dtypes) and refused when asked for.
void TestPickle::itemsizeZeroWithHugeShapeIsOpaque() {
  for (const bool fortran : {true, false}) {
    const std::string p = "\x80\x02" + opNdarray("U0", {std::uint64_t{1} << 31, std::uint64_t{1} << 31}, fortran, "", 0) + ".";
    QElapsedTimer clock;
    clock.start();
    const auto doc = io::parsePickle(bytesOf(p), "u0.pkl");
    QVERIFY(clock.elapsed() < 2000);
    QVERIFY(doc.root().kind != Kind::Array);
    QVERIFY_THROWS_EXCEPTION(io::FormatError, io::pickleArray(doc.root(), doc.source(), "v_template"));
  }
  // The same for a state whose elsize is absurd, and for a 'U' count that overflows 4 * count.
  const std::string big = "\x80\x02" + opNdarray("U8", {2}, false, "", std::uint64_t{1} << 31) + ".";
  QVERIFY(io::parsePickle(bytesOf(big), "u.pkl").root().kind != Kind::Array);
  const std::string wraps = "\x80\x02" + opNdarray("U4611686018427387904", {3}, false, "", 0) + ".";
  QVERIFY(io::parsePickle(bytesOf(wraps), "u.pkl").root().kind != Kind::Array);
}

// SETITEMS compared each new key with every earlier one (and converted both Python 2 strs to
// UTF-8 to do it): 100,000 keys took ~10^10 conversions. Now a hash index: linear.
void TestPickle::setItemsIsLinear() {
  constexpr int kKeys = 100000;
  std::string p = "\x80\x02}(";
  for (int i = 0; i < kKeys; ++i) {
    const std::string key = "k" + std::to_string(i);
    p += "U" + std::string(1, static_cast<char>(key.size())) + key + "J" + le(static_cast<std::uint32_t>(i), 4);
  }
  p += "U\x02k7K\x2au.";  // a repeated key replaces the value, as in Python
  QElapsedTimer clock;
  clock.start();
  const auto doc = io::parsePickle(bytesOf(p), "keys.pkl");
  QVERIFY2(clock.elapsed() < 3000, qPrintable(QString::number(clock.elapsed()) + " ms"));
  QCOMPARE(doc.root().entries.size(), std::size_t{kKeys});
  QCOMPARE(doc.root().find("k7")->integer, std::int64_t{42});
  QCOMPARE(doc.root().find("k99999")->integer, std::int64_t{99999});
}

// A memoised megabyte copied by a 6-byte bytes(b) REDUCE, 300 times: 1 MB of input made 300 MB.
// What parsing copies is bounded by a budget that grows with the input: refused, naming the file.
void TestPickle::memoisedCopiesAreBounded() {
  std::string p = "\x80\x02" + opBytes(std::string(1 << 20, 'x')) + "q\x00"s + opGlobal("__builtin__", "bytes") + "q\x01" + "0";
  p += "(";
  for (int i = 0; i < 300; ++i) p += "h\x01h\x00\x85R"s;
  p += "l.";
  try {
    const auto doc = io::parsePickle(bytesOf(p), "amplified.pkl");
    QFAIL(qPrintable("parsed into " + QString::number(doc.root().items.size()) + " copies"));
  } catch (const io::FormatError& e) {
    QVERIFY2(QString(e.what()).contains("amplified.pkl") && QString(e.what()).contains("expands to more than"), e.what());
  }
  // The same with a few copies is an ordinary pickle.
  std::string few = "\x80\x02" + opBytes(std::string(1 << 20, 'x')) + "q\x00"s + opGlobal("__builtin__", "bytes") + "q\x01" + "0(";
  for (int i = 0; i < 3; ++i) few += "h\x01h\x00\x85R"s;
  few += "l.";
  QCOMPARE(io::parsePickle(bytesOf(few), "few.pkl").root().items.size(), std::size_t{3});
}

// A csr_matrix of shape (16, 2^36) with no entries is 17 indptr values in the file and 2^40
// doubles dense: refused before anything is allocated (before, std::bad_alloc escaped).
void TestPickle::hugeSparseShapeRefusedBeforeAllocating() {
  std::string p = "\x80\x02" + opGlobal("scipy.sparse._csr", "csr_matrix") + ")\x81}(";
  p += opText("_shape") + "(K\x10" + opLong(std::uint64_t{1} << 36) + "t";
  p += opText("data") + opNdarray("f8", {0}, false, "", 8);
  p += opText("indices") + opNdarray("i4", {0}, false, "", 4);
  p += opText("indptr") + opNdarray("i4", {17}, false, std::string(17 * 4, '\0'), 4);
  p += "ub.";
  const auto doc = io::parsePickle(bytesOf(p), "sparse.pkl");
  try {
    const auto m = io::pickleDenseMatrix(doc.root(), doc.source(), "J_regressor");
    QFAIL(qPrintable("made dense as " + QString::fromStdString(m.shapeString())));
  } catch (const io::FormatError& e) {
    QVERIFY2(QString(e.what()).contains("sparse.pkl") && QString(e.what()).contains("68719476736"), e.what());
  }
}

QTEST_GUILESS_MAIN(TestPickle)
#include "test_pickle.moc"
