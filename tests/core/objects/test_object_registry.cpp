// The object registry: seeded with HO-Cap's 64 objects once, search by id and name, adding a
// user's mesh with units proposed from its size, update/remove with times, clear errors for a
// corrupt file, a newer schema and a held write lock, and no lost rows when two threads or
// several `hocap objects add` processes write at once (WAL, busy timeout, transactions).
#include <Eigen/Geometry>
#include <QElapsedTimer>
#include <QProcess>
#include <QtTest>
#include <atomic>
#include <mutex>
#include <sstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "io/format_error.h"
#include "objects/object_import.h"
#include "objects/object_registry.h"
#include "test_support.h"

using namespace hocap;
using objects::ObjectRecord;
using objects::ObjectRegistry;
namespace fs = std::filesystem;

class TestObjectRegistry : public QObject {
  Q_OBJECT
 private slots:
  void seedsHocapObjectsOnce();
  void defaultPathFollowsEnvironment();
  void searchesIdAndNameIgnoringCase();
  void addsMeshWithProposedUnits();
  void updateAndRemoveKeepTimes();
  void storesSymmetryAndKeypoints();
  void hostileKeypointsAndSymmetryRefused();
  void corruptFileIsAClearError();
  void newerSchemaIsRefused();
  void twoThreadsWritingLoseNothing();
  void concurrentProcessesLoseNothing();
  void heldWriteLockGivesRegistryBusy();
  void bakesScaledSdfAndHonoursCancel();
  void cliListShowAddAndBadInput();
};

namespace {

using test::writeBoxObj;

QString py(const fs::path& db, const QString& code) {
  return test::runPython("import sqlite3, sys\ncon = sqlite3.connect(sys.argv[1])\n" + code, {test::qs(db)}).out.trimmed();
}

}  // namespace

void TestObjectRegistry::seedsHocapObjectsOnce() {
  test::TempDir tmp("registry_seed");
  const fs::path file = tmp.path() / "sub" / "objects.sqlite";  // the folder is made too
  {
    ObjectRegistry reg(file);
    QCOMPARE(reg.count(), 64);
    const auto all = reg.all();
    QCOMPARE(all.front().id, std::string("G01_1"));  // hocap-objects.tsv order
    QCOMPARE(all.back().id, std::string("G22_4"));
    const auto r = reg.find("G01_1");
    QVERIFY(r);
    QCOMPARE(r->name, std::string("fruit_snacks"));
    QCOMPARE(r->textured_mesh, fs::path("models/G01_1/textured_mesh.obj"));
    QCOMPARE(r->cleaned_mesh, fs::path("models/G01_1/cleaned_mesh_10000.obj"));
    QCOMPARE(objects::resolveMeshPath(r->cleaned_mesh, "/data/hocap"), fs::path("/data/hocap/models/G01_1/cleaned_mesh_10000.obj"));
    QVERIFY(r->symmetry.kind == objects::Symmetry::Kind::None);
    QCOMPARE(r->units_scale, 1.0);
    QVERIFY(r->keypoint_vertices.empty());
    QVERIFY(QString::fromStdString(r->created).endsWith('Z'));
    QVERIFY(!reg.find("RIGHT_HAND"));
    QVERIFY(reg.remove("G22_4"));
  }
  // Reopening does not seed again, and the file says what it is to any SQLite reader.
  ObjectRegistry again(file);
  QCOMPARE(again.count(), 63);
  QCOMPARE(py(file, "print(con.execute('pragma user_version').fetchone()[0], con.execute('pragma journal_mode').fetchone()[0])"),
           QString("%1 wal").arg(ObjectRegistry::kSchemaVersion));
}

void TestObjectRegistry::defaultPathFollowsEnvironment() {
  const QByteArray oldReg = qgetenv("HOCAP_REGISTRY"), oldXdg = qgetenv("XDG_DATA_HOME"), oldHome = qgetenv("HOME");
  qputenv("HOCAP_REGISTRY", "/tmp/x/reg.sqlite");
  QCOMPARE(ObjectRegistry::defaultPath(), fs::path("/tmp/x/reg.sqlite"));
  qunsetenv("HOCAP_REGISTRY");
  qputenv("XDG_DATA_HOME", "/tmp/xdg");
  QCOMPARE(ObjectRegistry::defaultPath(), fs::path("/tmp/xdg/hocap-studio/objects.sqlite"));
  qunsetenv("XDG_DATA_HOME");
  qputenv("HOME", "/home/someone");
  QCOMPARE(ObjectRegistry::defaultPath(), fs::path("/home/someone/.local/share/hocap-studio/objects.sqlite"));
  qputenv("HOME", oldHome);
  if (!oldXdg.isEmpty()) qputenv("XDG_DATA_HOME", oldXdg);
  if (!oldReg.isEmpty()) qputenv("HOCAP_REGISTRY", oldReg);
}

void TestObjectRegistry::searchesIdAndNameIgnoringCase() {
  test::TempDir tmp("registry_search");
  ObjectRegistry reg(tmp.path() / "objects.sqlite");
  auto ids = [&](const std::string& text) {
    QStringList out;
    for (const auto& r : reg.search(text)) out << QString::fromStdString(r.id);
    return out;
  };
  QCOMPARE(ids("fruit"), QStringList{"G01_1"});
  QCOMPARE(ids("FRUIT_sn"), QStringList{"G01_1"});
  QCOMPARE(ids("g01_"), (QStringList{"G01_1", "G01_2", "G01_3", "G01_4"}));
  QVERIFY(ids("spatula").contains("G19_2") && ids("spatula").contains("G22_4"));
  QCOMPARE(ids("").size(), 64);
  QVERIFY(ids("%").isEmpty());  // no LIKE wildcards
  QVERIFY(ids("no such thing").isEmpty());
  // '_' is a character, not "any character": "G0_" matches nothing.
  QVERIFY(ids("G0_").isEmpty());
}

void TestObjectRegistry::addsMeshWithProposedUnits() {
  test::TempDir tmp("registry_add");
  const auto mm = writeBoxObj(tmp.path() / "box_mm.obj", 182, 60, 40);
  const auto m = writeBoxObj(tmp.path() / "box_m.obj", 0.182, 0.06, 0.04);
  const auto inspected = objects::inspectMesh(mm);
  QVERIFY(inspected.proposal.units == objects::Units::Millimetres);
  QCOMPARE(inspected.proposal.extent, 182.0);
  QVERIFY(inspected.vertices >= 8);  // assimp may split corners per face
  QCOMPARE(inspected.faces, 12);
  QVERIFY(objects::inspectMesh(m).proposal.units == objects::Units::Metres);
  QVERIFY_THROWS_EXCEPTION(io::FormatError, objects::inspectMesh(tmp.path() / "missing.obj"));

  ObjectRegistry reg(tmp.path() / "objects.sqlite");
  const auto stored = reg.add(objects::recordForMesh(mm, "box_1", "cardboard_box", inspected.proposal.units));
  QVERIFY(!stored.created.empty());
  QCOMPARE(stored.created, stored.modified);
  const auto back = reg.find("box_1");
  QVERIFY(back);
  QCOMPARE(*back, stored);
  QVERIFY(back->cleaned_mesh.is_absolute());
  QCOMPARE(back->cleaned_mesh, fs::absolute(mm).lexically_normal());
  QCOMPARE(back->units_scale, 0.001);
  QCOMPARE(reg.all().back().id, std::string("box_1"));  // user objects follow HO-Cap's
  // Ids are unique, names are not.
  QVERIFY_THROWS_EXCEPTION(objects::RegistryError, reg.add(objects::recordForMesh(m, "box_1", "other", objects::Units::Metres)));
  reg.add(objects::recordForMesh(m, "box_2", "cardboard_box", objects::Units::Metres));
  QCOMPARE(reg.search("cardboard").size(), std::size_t(2));
  QVERIFY_THROWS_EXCEPTION(objects::RegistryError, reg.add(objects::recordForMesh(m, "", "x", objects::Units::Metres)));
}

void TestObjectRegistry::updateAndRemoveKeepTimes() {
  test::TempDir tmp("registry_update");
  ObjectRegistry reg(tmp.path() / "objects.sqlite");
  auto r = *reg.find("G01_4");
  QCOMPARE(r.name, std::string("hammer"));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  r.name = "claw_hammer";
  r.units_scale = 0.001;
  const auto updated = reg.update(r);
  QCOMPARE(updated.created, r.created);
  QVERIFY2(updated.modified > r.modified, (updated.modified + " vs " + r.modified).c_str());
  const auto back = *reg.find("G01_4");
  QCOMPARE(back.name, std::string("claw_hammer"));
  QCOMPARE(back.modified, updated.modified);
  QCOMPARE(back.created, r.created);
  ObjectRecord ghost;
  ghost.id = "nope";
  QVERIFY_THROWS_EXCEPTION(objects::RegistryError, reg.update(ghost));
  QVERIFY(reg.remove("G01_4"));
  QVERIFY(!reg.remove("G01_4"));
  QVERIFY(!reg.find("G01_4"));
  QCOMPARE(reg.count(), 63);
}

void TestObjectRegistry::storesSymmetryAndKeypoints() {
  test::TempDir tmp("registry_symmetry");
  ObjectRegistry reg(tmp.path() / "objects.sqlite");
  auto r = *reg.find("G20_2");
  r.symmetry.kind = objects::Symmetry::Kind::Continuous;
  r.symmetry.axis = Eigen::Vector3d(0, 1, 0);
  r.keypoint_vertices = {12, 400, 9999};
  const auto u = reg.update(r);
  QCOMPARE(*reg.find("G20_2"), u);
  auto d = *reg.find("G01_1");
  d.symmetry.kind = objects::Symmetry::Kind::Discrete;
  d.symmetry.rotations = {Eigen::Matrix3d(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()))};
  reg.update(d);
  const auto back = *reg.find("G01_1");
  QVERIFY(back.symmetry.kind == objects::Symmetry::Kind::Discrete);
  QCOMPARE(back.symmetry.rotations.size(), std::size_t(1));
  QVERIFY(back.symmetry.rotations[0].isApprox(d.symmetry.rotations[0]));
}

// The registry is a file handed around: keypoint vertices are indices (get<std::vector<int>>
// wrapped 4294967297 to vertex 1), and its JSON columns are parsed bounded.
void TestObjectRegistry::hostileKeypointsAndSymmetryRefused() {
  test::TempDir tmp("registry_hostile");
  const fs::path file = tmp.path() / "objects.sqlite";
  { ObjectRegistry reg(file); }
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  const std::vector<std::pair<std::string, std::string>> cases{
      {"[4294967297]", "{}"}, {"[-3]", "{}"}, {"{\"a\": 1}", "{}"}, {deep, "{}"}, {"[]", "{\"kind\": 5}"}, {"[]", "[]"}};
  for (const auto& [keypoints, symmetry] : cases) {
    test::writeText(fs::path(file.string() + ".keypoints"), keypoints);
    test::writeText(fs::path(file.string() + ".symmetry"), symmetry);
    py(file, "k = open(sys.argv[1] + '.keypoints').read()\ns = open(sys.argv[1] + '.symmetry').read()\n"
             "con.execute('UPDATE objects SET keypoints = ?, symmetry = ? WHERE id = ?', (k, s, 'G01_1'))\ncon.commit()");
    ObjectRegistry reg(file);
    try {
      reg.find("G01_1");
      QFAIL(qPrintable(QString::fromStdString("read: " + keypoints.substr(0, 40) + " " + symmetry)));
    } catch (const objects::RegistryError& e) {
      QVERIFY2(QString(e.what()).contains("G01_1"), e.what());
    }
  }
}

void TestObjectRegistry::corruptFileIsAClearError() {
  test::TempDir tmp("registry_corrupt");
  // Not SQLite at all.
  const fs::path junk = tmp.path() / "junk.sqlite";
  test::writeText(junk, std::string(8192, 'x'));
  try {
    ObjectRegistry reg(junk);
    QFAIL("a text file opened as a registry");
  } catch (const objects::RegistryError& e) {
    QVERIFY2(QString(e.what()).startsWith(test::qs(junk)), e.what());
    QVERIFY2(QString(e.what()).contains("not a usable object registry"), e.what());
    QCOMPARE(e.file(), junk);
  }
  // A real registry whose table pages were overwritten: the header reads, the rows do not.
  const fs::path broken = tmp.path() / "broken.sqlite";
  { ObjectRegistry reg(broken); }
  {
    std::string bytes = test::readText(broken);
    QVERIFY(bytes.size() > 8192);
    for (std::size_t i = 4096; i < bytes.size(); ++i) bytes[i] = static_cast<char>(0xA5);
    test::writeText(broken, bytes);
  }
  try {
    ObjectRegistry reg(broken);
    reg.all();
    QFAIL("a damaged registry read without an error");
  } catch (const objects::RegistryError& e) {
    QVERIFY2(QString(e.what()).startsWith(test::qs(broken)), e.what());
  }
  // A folder where the file should be.
  QVERIFY_THROWS_EXCEPTION(objects::RegistryError, ObjectRegistry(tmp.path()));
}

void TestObjectRegistry::newerSchemaIsRefused() {
  test::TempDir tmp("registry_newer");
  const fs::path file = tmp.path() / "objects.sqlite";
  { ObjectRegistry reg(file); }
  py(file, "con.execute('pragma user_version = 99'); con.commit()");
  try {
    ObjectRegistry reg(file);
    QFAIL("opened a newer schema");
  } catch (const objects::RegistryError& e) {
    QVERIFY2(QString(e.what()).contains("newer HO-Cap Studio (schema 99"), e.what());
  }
}

void TestObjectRegistry::twoThreadsWritingLoseNothing() {
  test::TempDir tmp("registry_threads");
  const fs::path file = tmp.path() / "objects.sqlite";
  const auto mesh = writeBoxObj(tmp.path() / "b.obj", 0.1, 0.1, 0.1);
  constexpr int kEach = 40;
  std::atomic<int> failures{0};
  std::string firstError;
  std::mutex errorMutex;
  // Both threads create the file too: the seeding must happen once.
  auto writer = [&](const std::string& prefix) {
    try {
      ObjectRegistry reg(file);
      for (int i = 0; i < kEach; ++i) {
        auto r = reg.add(objects::recordForMesh(mesh, prefix + std::to_string(i), "box", objects::Units::Metres));
        r.name = "box_" + prefix;
        reg.update(r);
        reg.search("box");
      }
    } catch (const std::exception& e) {
      ++failures;
      std::lock_guard lock(errorMutex);
      firstError = e.what();
    }
  };
  std::thread a(writer, "a"), b(writer, "b");
  a.join();
  b.join();
  QVERIFY2(failures == 0, firstError.c_str());
  ObjectRegistry reg(file);
  QCOMPARE(reg.count(), 64 + 2 * kEach);
  QCOMPARE(reg.search("box_a").size(), std::size_t(kEach));
  QCOMPARE(reg.search("box_b").size(), std::size_t(kEach));
}

void TestObjectRegistry::concurrentProcessesLoseNothing() {
  test::TempDir tmp("registry_processes");
  const fs::path file = tmp.path() / "objects.sqlite";  // none yet: the processes race to create it
  const auto mesh = writeBoxObj(tmp.path() / "b.obj", 120, 80, 30);
  constexpr int kProcesses = 6;
  std::vector<std::unique_ptr<QProcess>> procs;
  for (int i = 0; i < kProcesses; ++i) {
    auto p = std::make_unique<QProcess>();
    p->start(HOCAP_CLI, {"objects", "add", test::qs(mesh), "--id", QString("proc_%1").arg(i), "--name", "box", "--registry",
                         test::qs(file), "--json"});
    procs.push_back(std::move(p));
  }
  for (int i = 0; i < kProcesses; ++i) {
    auto& p = *procs[static_cast<std::size_t>(i)];
    QVERIFY(p.waitForFinished(60000));
    const QString err = QString::fromUtf8(p.readAllStandardError());
    QVERIFY2(p.exitCode() == 0, qPrintable(err));
    const auto j = nlohmann::json::parse(p.readAllStandardOutput().toStdString());
    QCOMPARE(j["object"]["units_scale"].get<double>(), 0.001);  // proposed: extent 120 -> mm
    QCOMPARE(j["proposal"]["units"].get<std::string>(), std::string("mm"));
    QVERIFY(err.contains("mm"));
  }
  ObjectRegistry reg(file);
  QCOMPARE(reg.count(), 64 + kProcesses);
  QCOMPARE(reg.search("proc_").size(), std::size_t(kProcesses));
}

void TestObjectRegistry::heldWriteLockGivesRegistryBusy() {
  test::TempDir tmp("registry_busy");
  const fs::path file = tmp.path() / "objects.sqlite";
  { ObjectRegistry reg(file); }
  // Another writer (Python's sqlite3, as independent as it gets) holds the write lock.
  QProcess holder;
  holder.start(HOCAP_TEST_PYTHON, {"-c",
                                   "import sqlite3, sys, time\n"
                                   "con = sqlite3.connect(sys.argv[1], isolation_level=None)\n"
                                   "con.execute('BEGIN IMMEDIATE')\n"
                                   "con.execute(\"UPDATE objects SET name = 'held' WHERE id = 'G01_1'\")\n"
                                   "print('locked', flush=True)\n"
                                   "sys.stdin.readline()\n",
                                   test::qs(file)});
  QVERIFY(holder.waitForReadyRead(20000));
  QCOMPARE(holder.readLine().trimmed(), QByteArray("locked"));

  ObjectRegistry reg(file, std::chrono::milliseconds(300));
  // Readers go on under WAL, seeing the last committed state.
  QCOMPARE(reg.find("G01_1")->name, std::string("fruit_snacks"));
  QElapsedTimer timer;
  timer.start();
  auto r = *reg.find("G01_2");
  r.name = "mine";
  try {
    reg.update(r);
    QFAIL("wrote through a held lock");
  } catch (const objects::RegistryBusy& e) {
    const QString msg = e.what();
    QVERIFY2(msg.startsWith(test::qs(file)), e.what());
    QVERIFY2(msg.contains("another HO-Cap Studio is writing"), e.what());
  }
  QVERIFY(timer.elapsed() >= 250);  // it did wait for the busy timeout
  QVERIFY(timer.elapsed() < 5000);
  holder.write("\n");
  QVERIFY(holder.waitForFinished(10000));  // exits without committing: rolled back
  reg.update(r);
  QCOMPARE(reg.find("G01_2")->name, std::string("mine"));
  QCOMPARE(reg.find("G01_1")->name, std::string("fruit_snacks"));
}

void TestObjectRegistry::bakesScaledSdfAndHonoursCancel() {
  test::TempDir tmp("registry_bake");
  const auto mesh = writeBoxObj(tmp.path() / "box_mm.obj", 100, 60, 40);
  const auto record = objects::recordForMesh(mesh, "box", "box", objects::Units::Millimetres);
  std::atomic<bool> cancel{true};
  QVERIFY(objects::bakeObjectSdf(record, {}, cancel, tmp.path() / "sdf").cancelled);
  QVERIFY(!fs::exists(tmp.path() / "sdf"));
  cancel = false;
  const auto baked = objects::bakeObjectSdf(record, {}, cancel, tmp.path() / "sdf");
  QVERIFY(!baked.cancelled);
  QVERIFY(fs::is_regular_file(baked.cache_file));
  // In metres: the box is 0.1 m long, the grid reaches 2 cm beyond it.
  const Eigen::Vector3d size = baked.grid.boxMax() - baked.grid.origin;
  QVERIFY2(std::abs(size.x() - 0.14) < 0.005, std::to_string(size.x()).c_str());
  QVERIFY(baked.grid.sample(Eigen::Vector3d(0.05, 0.03, 0.02)) < 0);  // the centre is inside
}

void TestObjectRegistry::cliListShowAddAndBadInput() {
  test::TempDir tmp("registry_cli");
  const QString file = test::qs(tmp.path() / "objects.sqlite");
  auto list = test::runCli({"objects", "list", "--registry", file, "--json"});
  QCOMPARE(list.exitCode, 0);
  QCOMPARE(nlohmann::json::parse(list.out.toStdString())["objects"].size(), std::size_t(64));
  list = test::runCli({"objects", "list", "spatula", "--registry", file});
  QCOMPARE(list.exitCode, 0);
  QVERIFY(list.out.contains("G19_2  blue_spatula"));
  QVERIFY(!list.out.contains("fruit_snacks"));
  const auto show = test::runCli({"objects", "show", "G01_1", "--registry", file, "--json"});
  QCOMPARE(show.exitCode, 0);
  QCOMPARE(nlohmann::json::parse(show.out.toStdString())["object"]["name"].get<std::string>(), std::string("fruit_snacks"));
  const auto unknown = test::runCli({"objects", "show", "G99_9", "--registry", file});
  QCOMPARE(unknown.exitCode, 2);
  QVERIFY2(unknown.err.contains(file) && unknown.err.contains("G99_9"), qPrintable(unknown.err));

  const auto mesh = writeBoxObj(tmp.path() / "b.obj", 0.1, 0.2, 0.1);
  const auto added = test::runCli({"objects", "add", test::qs(mesh), "--id", "mine", "--name", "my box", "--units", "mm", "--registry", file});
  QCOMPARE(added.exitCode, 0);  // the user's word beats the proposal
  QVERIFY(added.out.contains("mine  my box  (mm"));
  const auto again = test::runCli({"objects", "add", test::qs(mesh), "--id", "mine", "--name", "x", "--registry", file});
  QCOMPARE(again.exitCode, 2);
  QVERIFY2(again.err.contains(file) && again.err.contains("already registered"), qPrintable(again.err));
  test::writeText(tmp.path() / "bad.obj", "this is no mesh\n");
  const auto badMesh = test::runCli({"objects", "add", test::qs(tmp.path() / "bad.obj"), "--id", "b", "--name", "b", "--registry", file});
  QCOMPARE(badMesh.exitCode, 2);
  QVERIFY2(badMesh.err.contains("bad.obj"), qPrintable(badMesh.err));
  const auto badUnits = test::runCli({"objects", "add", test::qs(mesh), "--id", "c", "--name", "c", "--units", "inch", "--registry", file});
  QCOMPARE(badUnits.exitCode, 2);
  test::writeText(tmp.path() / "junk.sqlite", std::string(4096, 'j'));
  const auto junk = test::runCli({"objects", "list", "--registry", test::qs(tmp.path() / "junk.sqlite")});
  QCOMPARE(junk.exitCode, 2);
  QVERIFY2(junk.err.contains("junk.sqlite"), qPrintable(junk.err));
}

QTEST_GUILESS_MAIN(TestObjectRegistry)
#include "test_object_registry.moc"
