// Object symmetries: the text a person types and the registry's JSON, the closest equivalent
// rotation (closed form for a continuous axis, checked against a fine search), the registry
// lookup the stages use (which never creates a registry), and `hocap objects set --symmetry`.
#include <Eigen/Geometry>
#include <QtTest>
#include <nlohmann/json.hpp>
#include <random>

#include "geometry/se3.h"
#include "objects/object_registry.h"
#include "objects/object_symmetry.h"
#include "test_support.h"

using namespace hocap;
using objects::Symmetry;
namespace fs = std::filesystem;

class TestObjectSymmetry : public QObject {
  Q_OBJECT
 private slots:
  void parsesAndDescribes();
  void badTextSaysWhatIsWrong();
  void jsonRoundTrip();
  void continuousClosedFormIsTheMinimum();
  void discreteTakesTheBestOfTheSet();
  void lookupNeverCreatesARegistry();
  void cliSetsSymmetryAndKeypoints();
};

namespace {

Eigen::Matrix3d randomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  return Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
}

}  // namespace

void TestObjectSymmetry::parsesAndDescribes() {
  QCOMPARE(objects::parseSymmetry("none").kind, Symmetry::Kind::None);
  const auto bottle = objects::parseSymmetry("continuous:z");
  QCOMPARE(bottle.kind, Symmetry::Kind::Continuous);
  QVERIFY(bottle.axis.isApprox(Eigen::Vector3d::UnitZ()));
  const auto tilted = objects::parseSymmetry("continuous:0,3,4");
  QVERIFY(tilted.axis.isApprox(Eigen::Vector3d(0, 0.6, 0.8)));
  QCOMPARE(objects::describeSymmetry(tilted), std::string("continuous:0,0.6,0.8"));
  const auto box = objects::parseSymmetry("discrete:x:4");
  QCOMPARE(box.rotations.size(), std::size_t{3});
  for (const char* text : {"none", "continuous:z", "continuous:y", "discrete:z:2", "discrete:x:4", "discrete:y:6"})
    QCOMPARE(objects::describeSymmetry(objects::parseSymmetry(text)), std::string(text));
  Symmetry odd;
  odd.kind = Symmetry::Kind::Discrete;
  odd.rotations = {Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix(),
                   Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix(),
                   Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix()};
  QCOMPARE(objects::describeSymmetry(odd), std::string("discrete (4 rotations)"));
}

void TestObjectSymmetry::badTextSaysWhatIsWrong() {
  const auto message = [](const std::string& text) {
    try {
      objects::parseSymmetry(text);
    } catch (const std::invalid_argument& e) {
      return QString(e.what());
    }
    return QString();
  };
  QVERIFY(message("continuous").contains("needs an axis"));
  QVERIFY(message("continuous:w").contains("'w'"));
  QVERIFY(message("continuous:0,0,0").contains("no direction"));
  QVERIFY(message("discrete:z").contains("count"));
  QVERIFY(message("discrete:z:1").contains("2 to 360"));
  QVERIFY(message("discrete:z:2x").contains("2 to 360"));
  QVERIFY(message("round").contains("expected none"));
}

void TestObjectSymmetry::jsonRoundTrip() {
  for (const char* text : {"none", "continuous:0,3,4", "discrete:z:3"}) {
    const auto s = objects::parseSymmetry(text);
    const auto back = objects::symmetryFromJson(objects::symmetryJson(s));
    QCOMPARE(back.kind, s.kind);
    QVERIFY(back.axis.isApprox(s.axis));
    QCOMPARE(back.rotations.size(), s.rotations.size());
    for (std::size_t i = 0; i < s.rotations.size(); ++i) QVERIFY(back.rotations[i].isApprox(s.rotations[i]));
  }
  QVERIFY_THROWS_EXCEPTION(std::invalid_argument, objects::symmetryFromJson(nlohmann::json{{"kind", "spiral"}}));
  QVERIFY_THROWS_EXCEPTION(std::invalid_argument, objects::symmetryFromJson(nlohmann::json{{"kind", "continuous"}}));
  QVERIFY_THROWS_EXCEPTION(std::invalid_argument,
                           objects::symmetryFromJson(nlohmann::json{{"kind", "discrete"}, {"rotations", {{2, 0, 0, 0, 1, 0, 0, 0, 1}}}}));
}

// The atan2 of the closed form must land on the angle a search over 0.01 degree steps finds,
// for random rotations and random axes, and the result must still be r times a turn about it.
void TestObjectSymmetry::continuousClosedFormIsTheMinimum() {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0, 1);
  for (int t = 0; t < 50; ++t) {
    Symmetry s;
    s.kind = Symmetry::Kind::Continuous;
    s.axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const Eigen::Matrix3d r = randomRotation(rng), reference = randomRotation(rng);
    const Eigen::Matrix3d c = objects::closestEquivalent(r, reference, s);
    const Eigen::AngleAxisd turn(r.transpose() * c);
    QVERIFY(turn.angle() < 1e-9 || std::abs(std::abs(turn.axis().dot(s.axis)) - 1) < 1e-9);
    double searched = M_PI;
    for (int step = 0; step < 36000; ++step) {
      const Eigen::Matrix3d candidate = r * Eigen::AngleAxisd(step * 2 * M_PI / 36000, s.axis).toRotationMatrix();
      searched = std::min(searched, geometry::rotationAngle(candidate, reference));
    }
    const double closed = geometry::rotationAngle(c, reference);
    QVERIFY2(closed <= searched + 1e-9, qPrintable(QString("closed form %1, search %2").arg(closed).arg(searched)));
    QCOMPARE(objects::symmetricAngle(r, reference, s), closed);
  }
  QCOMPARE(objects::symmetricAngle(Eigen::Matrix3d::Identity(), Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                                   objects::parseSymmetry("continuous:z")),
           0.0);
}

void TestObjectSymmetry::discreteTakesTheBestOfTheSet() {
  const auto box = objects::parseSymmetry("discrete:z:2");
  const Eigen::Matrix3d r = Eigen::AngleAxisd(M_PI + 0.1, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  QVERIFY(std::abs(objects::symmetricAngle(r, Eigen::Matrix3d::Identity(), box) - 0.1) < 1e-12);
  // A quarter turn is not one of its symmetries.
  const Eigen::Matrix3d quarter = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  QVERIFY(std::abs(objects::symmetricAngle(quarter, Eigen::Matrix3d::Identity(), box) - M_PI / 2) < 1e-12);
  QCOMPARE(objects::symmetricAngle(quarter, Eigen::Matrix3d::Identity(), Symmetry{}), geometry::rotationAngle(quarter, Eigen::Matrix3d::Identity()));
}

void TestObjectSymmetry::lookupNeverCreatesARegistry() {
  test::TempDir tmp("symmetry_lookup");
  const fs::path file = tmp.path() / "objects.sqlite";
  const auto none = objects::registeredSymmetries({"G01_1", "mine"}, file);
  QCOMPARE(none.size(), std::size_t{2});
  QCOMPARE(none.at("G01_1").kind, Symmetry::Kind::None);
  QVERIFY(!fs::exists(file));
  {
    objects::ObjectRegistry reg(file);
    auto r = *reg.find("G01_1");
    r.symmetry = objects::parseSymmetry("continuous:z");
    reg.update(r);
  }
  const auto mtime = fs::last_write_time(file);
  const auto size = fs::file_size(file);
  const auto found = objects::registeredSymmetries({"G01_1", "mine"}, file);
  QCOMPARE(fs::last_write_time(file), mtime);  // read, never written
  QCOMPARE(fs::file_size(file), size);
  QVERIFY(!fs::exists(fs::path(file.string() + "-wal")) || fs::file_size(fs::path(file.string() + "-wal")) == 0);
  // A read-only registry (a lab's shared one) is read all the same.
  fs::permissions(file, fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write, fs::perm_options::remove);
  QCOMPARE(objects::registeredSymmetries({"G01_1"}, file).at("G01_1").kind, Symmetry::Kind::Continuous);
  fs::permissions(file, fs::perms::owner_write, fs::perm_options::add);
  QCOMPARE(found.at("G01_1").kind, Symmetry::Kind::Continuous);
  QCOMPARE(found.at("mine").kind, Symmetry::Kind::None);
  test::writeText(tmp.path() / "junk.sqlite", std::string(4096, 'j'));
  QVERIFY_THROWS_EXCEPTION(objects::RegistryError, objects::registeredSymmetries({"G01_1"}, tmp.path() / "junk.sqlite"));
}

void TestObjectSymmetry::cliSetsSymmetryAndKeypoints() {
  test::TempDir tmp("symmetry_cli");
  const QString file = test::qs(tmp.path() / "objects.sqlite");
  const auto set = test::runCli({"objects", "set", "G02_1", "--symmetry", "discrete:z:2", "--keypoints", "3,17,250,900", "--registry", file});
  QCOMPARE(set.exitCode, 0);
  QVERIFY2(set.out.contains("symmetry discrete:z:2"), qPrintable(set.out));
  const auto show = test::runCli({"objects", "show", "G02_1", "--registry", file, "--json"});
  const auto j = nlohmann::json::parse(show.out.toStdString())["object"];
  QCOMPARE(j["symmetry"]["kind"].get<std::string>(), std::string("discrete"));
  QCOMPARE(j["keypoint_vertices"], nlohmann::json({3, 17, 250, 900}));
  const auto text = test::runCli({"objects", "show", "G02_1", "--registry", file});
  QVERIFY2(text.out.contains("symmetry       discrete:z:2"), qPrintable(text.out));

  const auto bad = test::runCli({"objects", "set", "G02_1", "--symmetry", "discrete:z", "--registry", file});
  QCOMPARE(bad.exitCode, 2);
  QVERIFY2(bad.err.contains("discrete needs an axis and a count"), qPrintable(bad.err));
  const auto badKeys = test::runCli({"objects", "set", "G02_1", "--keypoints", "3,x", "--registry", file});
  QCOMPARE(badKeys.exitCode, 2);
  QVERIFY2(badKeys.err.contains("'x'"), qPrintable(badKeys.err));
  const auto unknown = test::runCli({"objects", "set", "G99_9", "--symmetry", "none", "--registry", file});
  QCOMPARE(unknown.exitCode, 2);
  QVERIFY(unknown.err.contains("G99_9"));
  const auto mesh = test::writeBoxObj(tmp.path() / "can.obj", 0.06, 0.06, 0.12);
  const auto added = test::runCli({"objects", "add", test::qs(mesh), "--id", "can", "--name", "can", "--symmetry", "continuous:z", "--registry", file});
  QCOMPARE(added.exitCode, 0);
  QCOMPARE(objects::registeredSymmetries({"can"}, tmp.path() / "objects.sqlite").at("can").kind, Symmetry::Kind::Continuous);
}

QTEST_GUILESS_MAIN(TestObjectSymmetry)
#include "test_object_symmetry.moc"
