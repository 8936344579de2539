// `hocap info` as a user runs it: the contract's JSON, values equal to numpy's, and for every
// kind of bad input exit code 2 with a message naming the file.
#include <QtTest>
#include <functional>
#include <nlohmann/json.hpp>

#include "test_support.h"

using namespace hocap;
using Mutation = std::function<void(const std::filesystem::path& root, const std::filesystem::path& seq)>;
Q_DECLARE_METATYPE(Mutation)

class TestInfoCommand : public QObject {
  Q_OBJECT
 private slots:
  void jsonMatchesNumpy_data();
  void jsonMatchesNumpy();
  void textReport();
  void badInput_data();
  void badInput();
  void usageAndVersion();
  void deepReadOfHostileLabel();
};

using hocap::test::qs;

void TestInfoCommand::jsonMatchesNumpy_data() {
  QTest::addColumn<QString>("layout");
  QTest::newRow("v2") << "v2";
  QTest::newRow("v1") << "v1";
}

void TestInfoCommand::jsonMatchesNumpy() {
  QFETCH(QString, layout);
  const auto root = test::sharedTree(layout.toStdString());
  const auto r = test::runCli({"info", qs(test::sequenceIn(root)), "--json"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
  const auto info = nlohmann::json::parse(r.out.toStdString());
  const auto expected = nlohmann::json::parse(test::readText(root / "expected.json"));
  for (const char* key : {"sequence", "num_frames", "cameras", "objects", "mano_sides", "annotations", "problems"})
    QVERIFY2(info.contains(key), key);
  QCOMPARE(info["num_frames"].get<int>(), 3);
  QVERIFY(info["problems"].empty());
  int realsense = 0;
  for (const auto& cam : info["cameras"]) {
    if (cam["kind"] != "realsense") continue;
    ++realsense;
    const auto& e = expected["cameras"][cam["serial"].get<std::string>()];
    QCOMPARE(cam["width"].get<int>(), 640);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) QCOMPARE(cam["K"][i][j].get<double>(), e["K"][i][j].get<double>());
      QVERIFY(std::abs(cam["center"][i].get<double>() - e["center"][i].get<double>()) < 1e-9);
    }
  }
  QCOMPARE(realsense, 8);
  QCOMPARE(info["objects"][0]["id"].get<std::string>(), std::string("G01_1"));
  QCOMPARE(info["objects"][0]["name"].get<std::string>(), std::string("fruit_snacks"));
  QCOMPARE(info["annotations"]["poses_o.npy"], nlohmann::json({2, 3, 7}));
  QCOMPARE(info["annotations"]["poses_m.npy"], nlohmann::json({2, 3, 51}));
  if (layout == "v2") {
    QCOMPARE(info["cameras"].size(), std::size_t{9});
    QCOMPARE(info["cameras"][8]["kind"].get<std::string>(), std::string("hololens"));
    QCOMPARE(info["cameras"][8]["center"][1].get<double>(), static_cast<double>(-0.6f));  // poses_pv frame 0
  }
}

void TestInfoCommand::textReport() {
  const auto r = test::runCli({"info", qs(test::sequenceIn(test::sharedTree()))});
  QCOMPARE(r.exitCode, 0);
  QVERIFY(r.out.contains("043422252387"));
  QVERIFY(r.out.contains("mustard_bottle"));
  QVERIFY(r.out.contains("no problems found"));
}

void TestInfoCommand::badInput_data() {
  QTest::addColumn<Mutation>("mutate");
  QTest::addColumn<QString>("file");  // what the message must name
  QTest::addColumn<QString>("words");
  auto py = [](const QString& code) {
    return [code](const std::filesystem::path&, const std::filesystem::path& seq) {
      const auto r = test::runPython(code, {qs(seq)});
      QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    };
  };
  QTest::newRow("missing calibration file")
      << Mutation([](auto& root, auto&) { std::filesystem::remove(root / "calibration/extrinsics/extrinsics_20231014.yaml"); })
      << "extrinsics_20231014.yaml" << "missing";
  QTest::newRow("serial in meta without intrinsics")
      << Mutation([](auto& root, auto&) { std::filesystem::remove(root / "calibration/intrinsics/046122250168.yaml"); })
      << "046122250168.yaml" << "intrinsics file is missing for camera 046122250168";
  QTest::newRow("truncated npy")
      << Mutation([](auto&, auto& seq) { std::filesystem::resize_file(seq / "poses_m.npy", 500); })
      << "poses_m.npy" << "truncated";
  QTest::newRow("npy of wrong dtype")
      << Mutation(py("import sys, numpy as np; np.save(sys.argv[1] + '/poses_o.npy', np.zeros((2, 3, 7), np.float64))"))
      << "poses_o.npy" << "dtype is float64, expected float32";
  QTest::newRow("npy of wrong shape")
      << Mutation(py("import sys, numpy as np; np.save(sys.argv[1] + '/poses_o.npy', np.zeros((3, 3, 7), np.float32))"))
      << "poses_o.npy" << "shape is (3, 3, 7), expected (2, 3, 7)";
  QTest::newRow("corrupt jpeg")
      << Mutation([](auto&, auto& seq) { std::filesystem::resize_file(seq / "037522251142/color_000001.jpg", 3000); })
      << "037522251142/color_000001.jpg" << "JPEG is truncated";
  QTest::newRow("corrupt png")
      << Mutation([](auto&, auto& seq) { test::writeText(seq / "108222250342/depth_000002.png", "\x89PNG\r\n\x1a\nbroken"); })
      << "108222250342/depth_000002.png" << "PNG is corrupt";
  QTest::newRow("frame missing in one view")
      << Mutation([](auto&, auto& seq) { std::filesystem::remove(seq / "115422250549/color_000002.jpg"); })
      << "115422250549/color_000002.jpg" << "colour image of frame 2 is missing";
  QTest::newRow("non-numeric yaml value")
      << Mutation([](auto& root, auto&) {
           const auto p = root / "calibration/intrinsics/105322251225.yaml";
           auto t = test::readText(p);
           t.replace(t.find("fx: "), 4, "fx: six hundred #");
           test::writeText(p, t);
         })
      << "105322251225.yaml" << "color.fx: expected a number, got 'six hundred'";
  QTest::newRow("extrinsics not rigid")
      << Mutation([](auto& root, auto&) {
           const auto p = root / "calibration/extrinsics/extrinsics_20231014.yaml";
           auto t = test::readText(p);
           const auto at = t.find("'117222250549': [") + std::string("'117222250549': [").size();
           t.replace(at, t.find(',', at) - at, "0.5");
           test::writeText(p, t);
         })
      << "extrinsics_20231014.yaml" << "117222250549 is not a rigid transform";
  QTest::newRow("corrupt label npz")
      << Mutation([](auto&, auto& seq) { std::filesystem::resize_file(seq / "043422252387/label_000002.npz", 200); })
      << "043422252387/label_000002.npz" << "npz";
  QTest::newRow("broken meta")
      << Mutation([](auto&, auto& seq) { test::writeText(seq / "meta.yaml", "num_frames: [unclosed\n"); })
      << "meta.yaml" << "YAML syntax error";
  // A serial is a path part (calibration/intrinsics/<serial>.yaml): this one would have made
  // info look for calibration/intrinsics/../../etc.yaml, outside the dataset.
  QTest::newRow("serial leaving the dataset")
      << Mutation([](auto&, auto& seq) {
           auto t = test::readText(seq / "meta.yaml");
           t.replace(t.find("serials: ['"), 11, "serials: ['../../etc', '");
           test::writeText(seq / "meta.yaml", t);
         })
      << "meta.yaml" << "'../../etc' holds a path separator";
  // NaN passes "fx <= 0" and every later check, and poisons every projection.
  QTest::newRow("nan focal length")
      << Mutation([](auto& root, auto&) {
           const auto p = root / "calibration/intrinsics/105322251225.yaml";
           auto t = test::readText(p);
           t.replace(t.find("fx: "), 4, "fx: .nan #");
           test::writeText(p, t);
         })
      << "105322251225.yaml" << "color.fx: expected a finite number, got '.nan'";
}

void TestInfoCommand::badInput() {
  QFETCH(Mutation, mutate);
  QFETCH(QString, file);
  QFETCH(QString, words);
  test::TempDir dir("info-bad");
  const auto root = test::copyTree(test::sharedTree(), dir.path() / "root");
  const auto seq = test::sequenceIn(root);
  mutate(root, seq);
  for (const bool json : {true, false}) {
    QStringList args{"info", qs(seq)};
    if (json) args << "--json";
    const auto r = test::runCli(args);
    QVERIFY2(r.exitCode == 2, qPrintable(QString("exit %1\n%2\n%3").arg(r.exitCode).arg(r.out, r.err)));
    if (!json) {
      QVERIFY2(r.out.contains(file) && r.out.contains(words), qPrintable(r.out));
      continue;
    }
    const auto info = nlohmann::json::parse(r.out.toStdString());  // still one valid document
    bool found = false;
    for (const auto& p : info["problems"]) {
      const auto f = QString::fromStdString(p["file"].get<std::string>());
      const auto m = QString::fromStdString(p["message"].get<std::string>());
      found |= f.contains(file) && m.contains(words);
    }
    QVERIFY2(found, qPrintable(QString::fromStdString(info["problems"].dump(1))));
  }
}

void TestInfoCommand::usageAndVersion() {
  auto r = test::runCli({"--version"});
  QCOMPARE(r.exitCode, 0);
  QVERIFY(r.out.startsWith("hocap "));
  r = test::runCli({"info", "--help"});
  QCOMPARE(r.exitCode, 0);
  QVERIFY(r.out.contains("--json"));
  r = test::runCli({"info"});
  QCOMPARE(r.exitCode, 2);  // SEQ is required
  r = test::runCli({"info", "/nonexistent/sequence"});
  QCOMPARE(r.exitCode, 2);
  QVERIFY(r.out.contains("/nonexistent/sequence"));
  r = test::runCli({"no-such-command"});
  QCOMPARE(r.exitCode, 2);
}

// A label npz whose obj_class_names declares '<U2305843009213693952' (2 items "needing"
// 2 * 2^63 = 0 bytes after wrap-around): `hocap info --deep` died of SIGSEGV reading the names.
// It must end in exit 2 with the file named, as any other bad file.
void TestInfoCommand::deepReadOfHostileLabel() {
  test::TempDir dir("info-hostile-label");
  const auto root = test::copyTree(test::sharedTree(), dir.path() / "root");
  const auto seq = test::sequenceIn(root);
  const auto r0 = test::runPython(R"(
import sys, struct, zipfile, numpy as np
path = sys.argv[1]
n = len(np.load(path)['obj_class_inds'])
assert n % 2 == 0, n  # an even count is what wraps the byte count to 0
header = "{'descr': '<U2305843009213693952', 'fortran_order': False, 'shape': (%d,), }" % n
header += ' ' * ((64 - (10 + len(header) + 1) % 64) % 64) + '\n'
with zipfile.ZipFile(path) as z:
    members = {m: z.read(m) for m in z.namelist()}
members['obj_class_names.npy'] = b'\x93NUMPY\x01\x00' + struct.pack('<H', len(header)) + header.encode()
with zipfile.ZipFile(path, 'w', zipfile.ZIP_DEFLATED) as z:
    for m, b in members.items(): z.writestr(m, b)
)", {qs(seq / "043422252387" / "label_000001.npz")});
  QVERIFY2(r0.exitCode == 0, qPrintable(r0.err));
  for (const bool json : {false, true}) {
    QStringList args{"info", qs(seq), "--deep"};
    if (json) args << "--json";
    const auto r = test::runCli(args);
    QVERIFY2(r.exitCode == 2, qPrintable(QString("exit %1\n%2\n%3").arg(r.exitCode).arg(r.out, r.err)));
    QVERIFY2(r.out.contains("043422252387/label_000001.npz") && r.out.contains("larger than numpy allows"), qPrintable(r.out));
  }
}

QTEST_GUILESS_MAIN(TestInfoCommand)
#include "test_info_command.moc"
