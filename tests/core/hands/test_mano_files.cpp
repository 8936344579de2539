// MANO file lookup: --mano-dir, then $HOCAP_MANO_DIR, then <dataset root>/mano_models/; when
// nothing is found the error names the file and every place looked in.
#include <QtTest>

#include <cstdlib>

#include "hands/mano_files.h"
#include "io/format_error.h"
#include "test_support.h"

using namespace hocap;
using hands::HandSide;

class TestManoFiles : public QObject {
  Q_OBJECT
 private slots:
  void init() { unsetenv("HOCAP_MANO_DIR"); }
  void cleanupTestCase() { unsetenv("HOCAP_MANO_DIR"); }
  void lookupOrderIsFlagThenEnvironmentThenDatasetRoot();
  void emptyEnvironmentAndEmptyArgumentsAreSkipped();
  void notFoundListsEveryPlace();
  void loadsTheModelFound();
};

namespace {
std::filesystem::path touch(const std::filesystem::path& p) {
  std::filesystem::create_directories(p.parent_path());
  test::writeText(p, "not parsed by the lookup");
  return p;
}
}  // namespace

void TestManoFiles::lookupOrderIsFlagThenEnvironmentThenDatasetRoot() {
  test::TempDir dir("mano-lookup");
  const auto flag = dir.path() / "flag", env = dir.path() / "env", root = dir.path() / "root";
  const auto inFlag = touch(flag / "MANO_RIGHT.pkl");
  const auto inEnv = touch(env / "MANO_RIGHT.pkl");
  const auto inRoot = touch(root / "mano_models" / "MANO_RIGHT.pkl");
  setenv("HOCAP_MANO_DIR", env.c_str(), 1);

  const auto places = hands::manoSearchPlaces(flag, root);
  QCOMPARE(places.size(), std::size_t{3});
  QCOMPARE(QString::fromStdString(places[0].origin), QStringLiteral("--mano-dir"));
  QCOMPARE(QString::fromStdString(places[1].origin), QStringLiteral("$HOCAP_MANO_DIR"));
  QCOMPARE(QString::fromStdString(places[2].origin), QStringLiteral("dataset root"));
  QVERIFY(places[2].dir == root / "mano_models");

  QVERIFY(hands::findManoModel(HandSide::Right, flag, root) == inFlag);
  std::filesystem::remove(inFlag);
  QVERIFY(hands::findManoModel(HandSide::Right, flag, root) == inEnv);  // flag folder lacks the file
  QVERIFY(hands::findManoModel(HandSide::Right, {}, root) == inEnv);
  unsetenv("HOCAP_MANO_DIR");
  QVERIFY(hands::findManoModel(HandSide::Right, flag, root) == inRoot);
  // The sides are looked up separately.
  const auto leftInFlag = touch(flag / "MANO_LEFT.pkl");
  QVERIFY(hands::findManoModel(HandSide::Left, flag, root) == leftInFlag);
  QVERIFY(hands::findManoModel(HandSide::Right, flag, root) == inRoot);
  QVERIFY_THROWS_EXCEPTION(io::FormatError, hands::findManoModel(HandSide::Left, {}, root));
}

void TestManoFiles::emptyEnvironmentAndEmptyArgumentsAreSkipped() {
  setenv("HOCAP_MANO_DIR", "", 1);
  QVERIFY(hands::manoSearchPlaces({}, {}).empty());
  test::TempDir dir("mano-empty");
  QCOMPARE(hands::manoSearchPlaces({}, dir.path()).size(), std::size_t{1});
  try {
    hands::findManoModel(HandSide::Right, {}, {});
    QFAIL("found a model with nowhere to look");
  } catch (const io::FormatError& e) {
    QVERIFY2(QString(e.what()).contains("--mano-dir") && QString(e.what()).contains("HOCAP_MANO_DIR"), e.what());
  }
}

void TestManoFiles::notFoundListsEveryPlace() {
  test::TempDir dir("mano-missing");
  const auto flag = dir.path() / "flag", env = dir.path() / "env", root = dir.path() / "root";
  touch(flag / "MANO_RIGHT.pkl");  // the other side does not count
  setenv("HOCAP_MANO_DIR", env.c_str(), 1);
  try {
    hands::findManoModel(HandSide::Left, flag, root);
    QFAIL("a missing model was found");
  } catch (const io::FormatError& e) {
    const QString what = e.what();
    QVERIFY2(what.startsWith("MANO_LEFT.pkl: "), qPrintable(what));
    for (const auto& p : {flag / "MANO_LEFT.pkl", env / "MANO_LEFT.pkl", root / "mano_models" / "MANO_LEFT.pkl"})
      QVERIFY2(what.contains(QString::fromStdString(p.string())), qPrintable(what));
    QVERIFY2(what.contains("(--mano-dir)") && what.contains("($HOCAP_MANO_DIR)") && what.contains("(dataset root)"), qPrintable(what));
    // In the order they are searched.
    QVERIFY(what.indexOf("flag") < what.indexOf("env") && what.indexOf("env") < what.indexOf("root"));
  }
}

// The dataset root's mano_models/ (where `hocap synth` puts the stand-in) is loaded from.
void TestManoFiles::loadsTheModelFound() {
  test::TempDir dir("mano-load");
  const auto r = test::runPython(QString::fromStdString(test::readText(HOCAP_MANO_FIXTURE_SCRIPT)),
                                 {QString::fromStdString((dir.path() / "fixture").string())});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  const auto root = dir.path() / "root";
  std::filesystem::create_directories(root / "mano_models");
  std::filesystem::copy_file(dir.path() / "fixture" / "MANO_RIGHT.pkl", root / "mano_models" / "MANO_RIGHT.pkl");
  const auto m = hands::loadManoModelFor(HandSide::Right, dir.path() / "nothing-here", root);
  QVERIFY(m.source == root / "mano_models" / "MANO_RIGHT.pkl");
  QCOMPARE(m.vTemplate.rows(), Eigen::Index{778});
  QVERIFY(m.side == HandSide::Right);
}

QTEST_GUILESS_MAIN(TestManoFiles)
#include "test_mano_files.moc"
