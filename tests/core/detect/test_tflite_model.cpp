// The TFLite reader and the net builder on hostile models: every offset, vtable, vector length,
// index and shape of a model is data from elsewhere. A tiny model written here (one CONV_2D)
// and, where packaging/setup.sh installed it, MediaPipe's real hand_landmark_full.tflite are
// corrupted one field at a time; each must end in io::FormatError naming the file, never in a
// read past the end, a loop of 2^31 or an allocation the bytes cannot back.
#include <QtTest>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>

#include "detect/tflite_model.h"
#include "detect/tflite_net_builder.h"
#include "io/format_error.h"
#include "test_support.h"

using namespace hocap;
namespace fs = std::filesystem;

namespace {

// --- a FlatBuffers writer, just enough for a TFLite model -------------------------------------
// Laid out front to back: a table's vtable just before it, its children after it (FlatBuffers'
// offsets point forward), so every position a test corrupts is known from `tags`.
struct Fb;
using FbPtr = std::shared_ptr<Fb>;
struct Fb {
  enum Kind { Table, Tables, Ints, Bytes } kind = Table;
  std::map<int, std::pair<int, std::int64_t>> scalars;  // field -> (byte width, value)
  std::map<int, FbPtr> children;                        // field -> offset to this
  std::vector<FbPtr> items;                             // Tables
  std::vector<std::int32_t> ints;                       // Ints
  std::string bytes;                                    // Bytes (strings and buffer data)
  std::string tag;                                      // its position is recorded under this
};

FbPtr table(std::map<int, std::pair<int, std::int64_t>> scalars, std::map<int, FbPtr> children = {}, std::string tag = {}) {
  auto t = std::make_shared<Fb>();
  t->scalars = std::move(scalars);
  t->children = std::move(children);
  t->tag = std::move(tag);
  return t;
}
FbPtr tables(std::vector<FbPtr> items, std::string tag = {}) {
  auto t = std::make_shared<Fb>();
  t->kind = Fb::Tables;
  t->items = std::move(items);
  t->tag = std::move(tag);
  return t;
}
FbPtr ints(std::vector<std::int32_t> v, std::string tag = {}) {
  auto t = std::make_shared<Fb>();
  t->kind = Fb::Ints;
  t->ints = std::move(v);
  t->tag = std::move(tag);
  return t;
}
FbPtr bytes(std::string v) {
  auto t = std::make_shared<Fb>();
  t->kind = Fb::Bytes;
  t->bytes = std::move(v);
  return t;
}
FbPtr floats(const std::vector<float>& v) {
  std::string b(v.size() * 4, '\0');
  std::memcpy(b.data(), v.data(), b.size());
  return bytes(b);
}

struct Written {
  std::vector<std::uint8_t> b;
  std::map<std::string, std::size_t> tags;
};

void put32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) { std::memcpy(b.data() + at, &v, 4); }
std::uint32_t get32(const std::vector<std::uint8_t>& b, std::size_t at) {
  std::uint32_t v;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}
void align4(std::vector<std::uint8_t>& b) { b.resize((b.size() + 3) / 4 * 4, 0); }

std::size_t write(Written& w, const Fb& n) {
  auto& b = w.b;
  align4(b);
  std::size_t pos = b.size();
  std::vector<std::pair<std::size_t, const Fb*>> pending;  // offsets to patch once their target is written
  if (n.kind == Fb::Table) {
    int fields = 0;
    for (const auto& [f, v] : n.scalars) fields = std::max(fields, f + 1);
    for (const auto& [f, v] : n.children) fields = std::max(fields, f + 1);
    const std::size_t vt = pos, vsize = 4 + 2 * static_cast<std::size_t>(fields);
    b.resize(vt + vsize, 0);
    align4(b);
    pos = b.size();
    b.resize(pos + 4, 0);
    std::vector<std::uint16_t> rel(static_cast<std::size_t>(fields), 0);
    for (int f = 0; f < fields; ++f) {
      if (const auto s = n.scalars.find(f); s != n.scalars.end()) {
        rel[static_cast<std::size_t>(f)] = static_cast<std::uint16_t>(b.size() - pos);
        const std::size_t at = b.size();
        b.resize(at + (s->second.first == 8 ? 8 : 4), 0);
        std::memcpy(b.data() + at, &s->second.second, static_cast<std::size_t>(s->second.first));  // little-endian host
      } else if (const auto c = n.children.find(f); c != n.children.end()) {
        rel[static_cast<std::size_t>(f)] = static_cast<std::uint16_t>(b.size() - pos);
        pending.emplace_back(b.size(), c->second.get());
        b.resize(b.size() + 4, 0);
      }
    }
    const auto vs = static_cast<std::uint16_t>(vsize), ts = static_cast<std::uint16_t>(b.size() - pos);
    std::memcpy(b.data() + vt, &vs, 2);
    std::memcpy(b.data() + vt + 2, &ts, 2);
    for (std::size_t f = 0; f < rel.size(); ++f) std::memcpy(b.data() + vt + 4 + 2 * f, &rel[f], 2);
    const auto soffset = static_cast<std::int32_t>(pos - vt);
    std::memcpy(b.data() + pos, &soffset, 4);
  } else if (n.kind == Fb::Tables) {
    b.resize(pos + 4 + 4 * n.items.size(), 0);
    put32(b, pos, static_cast<std::uint32_t>(n.items.size()));
    for (std::size_t i = 0; i < n.items.size(); ++i) pending.emplace_back(pos + 4 + 4 * i, n.items[i].get());
  } else if (n.kind == Fb::Ints) {
    b.resize(pos + 4 + 4 * n.ints.size(), 0);
    put32(b, pos, static_cast<std::uint32_t>(n.ints.size()));
    if (!n.ints.empty()) std::memcpy(b.data() + pos + 4, n.ints.data(), 4 * n.ints.size());
  } else {
    b.resize(pos + 4 + n.bytes.size() + 1, 0);  // strings end in a NUL
    put32(b, pos, static_cast<std::uint32_t>(n.bytes.size()));
    std::memcpy(b.data() + pos + 4, n.bytes.data(), n.bytes.size());
  }
  if (!n.tag.empty()) w.tags[n.tag] = pos;
  for (const auto& [at, child] : pending) {
    const std::size_t target = write(w, *child);
    put32(b, at, static_cast<std::uint32_t>(target - at));
  }
  return pos;
}

// A model of one CONV_2D (3x3, 3 -> 4 channels, SAME) on an 8x8 input; `change` may edit the
// parts before they are written (shapes, options, the weights).
struct TinyModel {
  std::vector<int> inputShape{1, 8, 8, 3}, weightShape{4, 3, 3, 3}, outputShape{1, 8, 8, 4};
  std::size_t weights = 4 * 3 * 3 * 3;
  std::int64_t stride = 1;
  std::vector<std::int32_t> opInputs{0, 1, -1};
  std::int64_t opcodeIndex = 0;
};

Written tinyModel(const TinyModel& m = {}) {
  auto tensor = [](const std::vector<int>& shape, std::int64_t buffer, const char* name, const char* tag) {
    return table({{1, {1, 0}}, {2, {4, buffer}}}, {{0, ints(shape, std::string(tag) + ".shape")}, {3, bytes(name)}}, tag);
  };
  const auto subgraph = table({}, {{0, tables({tensor(m.inputShape, 0, "input", "t0"), tensor(m.weightShape, 1, "weights", "t1"),
                                               tensor(m.outputShape, 0, "output", "t2")},
                                              "tensors")},
                                   {1, ints({0})},
                                   {2, ints({2})},
                                   {3, tables({table({{0, {4, m.opcodeIndex}}},
                                                     {{1, ints(m.opInputs, "op.inputs")}, {2, ints({2})},
                                                      {4, table({{0, {1, 0}}, {1, {4, m.stride}}, {2, {4, m.stride}}}, {}, "conv.options")}},
                                                     "op")})}},
                              "subgraph");
  const auto model = table({{0, {4, 3}}},
                           {{1, tables({table({{0, {1, 3}}, {3, {4, 3}}})})},
                            {2, tables({subgraph}, "subgraphs")},
                            {4, tables({table({}), table({}, {{0, floats(std::vector<float>(m.weights, 0.25f))}})})}},
                           "model");
  Written w;
  w.b.resize(8, 0);
  std::memcpy(w.b.data() + 4, "TFL3", 4);
  const std::size_t root = write(w, *model);
  put32(w.b, 0, static_cast<std::uint32_t>(root));
  return w;
}

// Written to `dir`; with HOCAP_CORPUS_OUT set, small ones also there (the fuzz seed corpus of
// the tflite harness is made this way).
fs::path save(const fs::path& dir, const std::string& name, const std::vector<std::uint8_t>& b) {
  const fs::path p = dir / name;
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  const QString corpus = qEnvironmentVariable("HOCAP_CORPUS_OUT");
  if (!corpus.isEmpty() && b.size() < 65536) fs::copy_file(p, fs::path(corpus.toStdString()) / name, fs::copy_options::overwrite_existing);
  return p;
}

// "FormatError: <message>" for a FormatError naming `file`; what else happened otherwise.
template <typename F>
QString outcome(const fs::path& file, F&& f) {
  try {
    f();
  } catch (const io::FormatError& e) {
    return e.file() == file ? QStringLiteral("FormatError: ") + e.what() : QStringLiteral("FormatError of another file: ") + e.what();
  } catch (const std::exception& e) {
    return QStringLiteral("NOT A FormatError: ") + e.what();
  }
  return QStringLiteral("no error");
}

void loadAndBuild(const fs::path& file) { detect::buildTfliteNet(detect::TfliteModel::load(file)); }

// --- navigating a real model, to find the fields to corrupt -----------------------------------
std::size_t fieldAt(const std::vector<std::uint8_t>& b, std::size_t table, int field) {
  std::int32_t soffset;
  std::memcpy(&soffset, b.data() + table, 4);
  const std::size_t vt = static_cast<std::size_t>(static_cast<std::int64_t>(table) - soffset);
  std::uint16_t vsize, rel = 0;
  std::memcpy(&vsize, b.data() + vt, 2);
  if (4 + 2 * static_cast<std::size_t>(field) + 2 <= vsize) std::memcpy(&rel, b.data() + vt + 4 + 2 * static_cast<std::size_t>(field), 2);
  return rel ? table + rel : 0;
}
std::size_t follow(const std::vector<std::uint8_t>& b, std::size_t at) { return at + get32(b, at); }

const char* kRealModel = "node_modules/@mediapipe/hands/hand_landmark_full.tflite";

}  // namespace

class TestTfliteModel : public QObject {
  Q_OBJECT
 private slots:
  void tinyModelLoadsAndBuilds();
  void truncatedModelRefused();
  void offsetPastTheEndRefused();
  void vectorLengthOfTwoToThe31Refused();
  void vtablePastTheEndRefused();
  void indicesAndShapesRefused();
  void builderRefusesWhatTheConstantsCannotBack();
  void realModelCorrupted();
};

void TestTfliteModel::tinyModelLoadsAndBuilds() {
  test::TempDir dir("tflite-tiny");
  const auto file = save(dir.path(), "tiny.tflite", tinyModel().b);
  const auto m = detect::TfliteModel::load(file);
  QCOMPARE(m.tensors.size(), std::size_t(3));
  QVERIFY(m.tensors[1].shape == (std::vector<int>{4, 3, 3, 3}));
  QCOMPARE(m.tensors[1].name, std::string("weights"));
  QCOMPARE(m.constantFloats(1).size(), std::size_t(108));
  QCOMPARE(m.operators.size(), std::size_t(1));
  QCOMPARE(m.operators[0].builtin, detect::op::Conv2d);
  QCOMPARE(m.operators[0].options.integer(1, 4, 0), std::int64_t(1));
  const auto net = detect::buildTfliteNet(m);
  QVERIFY(net.inputShape == (std::vector<int>{1, 8, 8, 3}));
  QCOMPARE(net.outputNames.size(), std::size_t(1));
  QVERIFY(net.file == file);
}

void TestTfliteModel::truncatedModelRefused() {
  test::TempDir dir("tflite-trunc");
  const auto whole = tinyModel().b;
  for (std::size_t keep : {whole.size() - 2, whole.size() / 2, std::size_t(24), std::size_t(9)}) {
    const auto file = save(dir.path(), "cut-" + std::to_string(keep) + ".tflite", std::vector<std::uint8_t>(whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(keep)));
    const QString o = outcome(file, [&] { loadAndBuild(file); });
    QVERIFY2(o.startsWith("FormatError: "), qPrintable(QString::number(keep) + " bytes: " + o));
  }
  // A packed range past the end of its file (MediaPipe's packed assets name one).
  const auto file = save(dir.path(), "tiny.tflite", whole);
  QVERIFY(outcome(file, [&] { detect::TfliteModel::load(file, whole.size() + 1, 16); }).startsWith("FormatError: "));
  QVERIFY(outcome(file, [&] { detect::TfliteModel::load(file, 8, ~std::size_t(0)); }).startsWith("FormatError: "));
}

void TestTfliteModel::offsetPastTheEndRefused() {
  test::TempDir dir("tflite-offset");
  const auto w = tinyModel();
  auto b = w.b;
  put32(b, 0, static_cast<std::uint32_t>(b.size() + 100));  // the root table
  auto file = save(dir.path(), "offset-root-past-end.tflite", b);
  QString o = outcome(file, [&] { loadAndBuild(file); });
  QVERIFY2(o.startsWith("FormatError: ") && o.contains("past the end"), qPrintable(o));
  // The subgraphs vector's offset, and a tensor's name offset, past the end.
  b = w.b;
  put32(b, fieldAt(b, w.tags.at("model"), 2), 0xFFFFFFF0u);
  file = save(dir.path(), "offset-subgraphs-past-end.tflite", b);
  o = outcome(file, [&] { loadAndBuild(file); });
  QVERIFY2(o.startsWith("FormatError: "), qPrintable(o));
  b = w.b;
  put32(b, fieldAt(b, w.tags.at("t1"), 3), static_cast<std::uint32_t>(b.size()));
  file = save(dir.path(), "offset-name-past-end.tflite", b);
  o = outcome(file, [&] { loadAndBuild(file); });
  QVERIFY2(o.startsWith("FormatError: "), qPrintable(o));
}

void TestTfliteModel::vectorLengthOfTwoToThe31Refused() {
  test::TempDir dir("tflite-length");
  const auto w = tinyModel();
  for (const char* tag : {"tensors", "t1.shape", "op.inputs", "subgraphs"}) {
    auto b = w.b;
    put32(b, w.tags.at(tag), 0x80000000u);
    const auto file = save(dir.path(), std::string("length-2pow31-") + tag + ".tflite", b);
    const QString o = outcome(file, [&] { loadAndBuild(file); });
    QVERIFY2(o.startsWith("FormatError: ") && o.contains("2147483648"), qPrintable(QString(tag) + ": " + o));
  }
}

void TestTfliteModel::vtablePastTheEndRefused() {
  test::TempDir dir("tflite-vtable");
  const auto w = tinyModel();
  for (const char* tag : {"model", "t1", "conv.options"}) {
    for (std::int32_t soffset : {-static_cast<std::int32_t>(w.b.size()), static_cast<std::int32_t>(w.tags.at(tag)) + 8, 0x7FFFFFFF}) {
      auto b = w.b;
      std::memcpy(b.data() + w.tags.at(tag), &soffset, 4);
      const auto file = save(dir.path(), std::string("vtable-") + tag + "-" + std::to_string(soffset) + ".tflite", b);
      const QString o = outcome(file, [&] {
        const auto m = detect::TfliteModel::load(file);
        for (const auto& op : m.operators) (void)op.options.integer(1, 4, 0);
        detect::buildTfliteNet(m);
      });
      QVERIFY2(o.startsWith("FormatError: ") && o.contains("vtable"), qPrintable(QString(tag) + " " + QString::number(soffset) + ": " + o));
    }
  }
  // A vtable that says it is larger than the bytes after it.
  auto b = w.b;
  std::int32_t soffset;
  std::memcpy(&soffset, b.data() + w.tags.at("model"), 4);
  const std::size_t vt = w.tags.at("model") - static_cast<std::size_t>(soffset);
  const std::uint16_t huge = 0xFFFE;
  std::memcpy(b.data() + vt, &huge, 2);
  const auto file = save(dir.path(), "vtable-size-past-end.tflite", b);
  const QString o = outcome(file, [&] { loadAndBuild(file); });
  QVERIFY2(o.startsWith("FormatError: "), qPrintable(o));
}

void TestTfliteModel::indicesAndShapesRefused() {
  test::TempDir dir("tflite-index");
  auto check = [&](const char* name, const TinyModel& m, const char* expect) {
    const auto file = save(dir.path(), std::string(name) + ".tflite", tinyModel(m).b);
    const QString o = outcome(file, [&] { loadAndBuild(file); });
    QVERIFY2(o.startsWith("FormatError: ") && o.contains(expect), qPrintable(QString(name) + ": " + o));
  };
  TinyModel m;
  m.opInputs = {0, 99, -1};
  check("tensor-index", m, "names tensor 99");
  m = {};
  m.opInputs = {-2, 1};
  check("negative-index", m, "names tensor -2");
  m = {};
  m.opcodeIndex = 7;
  check("opcode", m, "operator code index");
  m = {};
  m.inputShape = {1, 1, 1, 1, 1, 1, 1, 1, 1};
  check("rank", m, "9 dimensions");
  m = {};
  m.opInputs = {0};
  check("arity", m, "input 1 is missing");
}

void TestTfliteModel::builderRefusesWhatTheConstantsCannotBack() {
  test::TempDir dir("tflite-build");
  auto check = [&](const char* name, const TinyModel& m, const char* expect) {
    const auto file = save(dir.path(), std::string(name) + ".tflite", tinyModel(m).b);
    const QString o = outcome(file, [&] { loadAndBuild(file); });
    QVERIFY2(o.startsWith("FormatError: ") && o.contains(expect), qPrintable(QString(name) + ": " + o));
  };
  TinyModel m;
  m.weights = 4;  // a 4x3x3x3 filter of 4 values: was read past the end of the constant
  check("short-weights", m, "the filter has 4 values, its shape needs 108");
  m = {};
  m.weightShape = {70000, 70000, 70000, 3};  // the weight Mat was allocated from these
  check("huge-filter", m, "dimension of 70000");
  m = {};
  m.weightShape = {60000, 60000, 3, 3};
  check("huge-product", m, "values, its shape needs");
  m = {};
  m.stride = 0;  // a division by zero in the SAME padding
  check("stride-0", m, "stride_w 0");
  m = {};
  m.inputShape = {1, 8, 8};
  check("input-rank", m, "3 dimensions, expected 4");
  m = {};
  m.inputShape = {1, -8, 8, 3};
  check("negative-dim", m, "dimension of -8");
}

// MediaPipe's real landmark model, corrupted where it matters (skipped only where setup.sh
// did not install it: the tiny model above covers every case anyway).
void TestTfliteModel::realModelCorrupted() {
  const fs::path real = fs::path(qEnvironmentVariable("HOME").toStdString()) / ".cache/hocap-studio/mediapipe" / kRealModel;
  if (!fs::exists(real)) QSKIP("no hand_landmark_full.tflite (packaging/setup.sh installs it)");
  std::vector<std::uint8_t> whole(fs::file_size(real));
  std::ifstream(real, std::ios::binary).read(reinterpret_cast<char*>(whole.data()), static_cast<std::streamsize>(whole.size()));
  test::TempDir dir("tflite-real");
  const auto good = save(dir.path(), "good.tflite", whole);
  QCOMPARE(outcome(good, [&] { loadAndBuild(good); }), QStringLiteral("no error"));

  const std::size_t root = get32(whole, 0);
  const std::size_t subgraph = follow(whole, follow(whole, fieldAt(whole, root, 2)) + 4);
  const std::size_t tensorsField = fieldAt(whole, subgraph, 0);
  const std::size_t tensors = follow(whole, tensorsField);
  const std::size_t tensor0 = follow(whole, tensors + 4);
  std::vector<std::pair<std::string, std::vector<std::uint8_t>>> cases;
  cases.emplace_back("truncated", std::vector<std::uint8_t>(whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(whole.size() / 2)));
  auto patched = [&](std::size_t at, std::uint32_t v) {
    auto b = whole;
    put32(b, at, v);
    return b;
  };
  cases.emplace_back("root-past-end", patched(0, static_cast<std::uint32_t>(whole.size() + 64)));
  cases.emplace_back("tensors-offset-past-end", patched(tensorsField, static_cast<std::uint32_t>(whole.size())));
  cases.emplace_back("tensors-2^31", patched(tensors, 0x80000000u));
  cases.emplace_back("shape-2^31", patched(follow(whole, fieldAt(whole, tensor0, 0)), 0x80000000u));
  cases.emplace_back("vtable-past-end", patched(tensor0, static_cast<std::uint32_t>(-static_cast<std::int32_t>(whole.size()))));
  cases.emplace_back("root-vtable-past-end", patched(root, static_cast<std::uint32_t>(-static_cast<std::int32_t>(whole.size()))));
  for (const auto& [name, b] : cases) {
    const auto file = save(dir.path(), name + ".tflite", b);
    const QString o = outcome(file, [&] { loadAndBuild(file); });
    QVERIFY2(o.startsWith("FormatError: "), qPrintable(QString::fromStdString(name) + ": " + o));
  }
}

QTEST_GUILESS_MAIN(TestTfliteModel)
#include "test_tflite_model.moc"
