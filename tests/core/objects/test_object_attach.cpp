// A registered object put into a recording: meta.yaml keeps every byte but object_ids (flow and
// block lists), its meshes land in models/<id>/ in metres whatever units they were registered
// in, the recording then loads with the object, and bad requests change nothing and say why.
#include <QtTest>
#include <nlohmann/json.hpp>

#include "io/format_error.h"
#include "io/mesh_io.h"
#include "io/sequence.h"
#include "io/sequence_meta.h"
#include "objects/object_attach.h"
#include "objects/object_import.h"
#include "test_support.h"

using namespace hocap;
namespace fs = std::filesystem;

class TestObjectAttach : public QObject {
  Q_OBJECT
 private slots:
  void rewritesOnlyObjectIds();
  void attachesAMillimetreMeshInMetres();
  void refusesWhatItCannotDo();
  void textureCopyIsAtomic();
  void textureOutsideTheModelIsNotCopied();
  void cliAttach();
};

namespace {

QString failure(const std::function<void()>& f) {
  try {
    f();
  } catch (const io::FormatError& e) {
    return e.what();
  }
  return {};
}

fs::path freshSequence(const test::TempDir& tmp) {
  return test::sequenceIn(test::copyTree(fs::path(HOCAP_TEST_DATA) / "synth_clean", tmp.path() / "root"));
}

// A one-triangle OBJ with an .mtl naming `texture` as its diffuse map.
fs::path writeTexturedObj(const fs::path& folder, const std::string& texture) {
  test::writeText(folder / "m.mtl", "newmtl m\nmap_Kd " + texture + "\n");
  test::writeText(folder / "m.obj", "mtllib m.mtl\nusemtl m\nv 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n");
  return folder / "m.obj";
}

}  // namespace

void TestObjectAttach::rewritesOnlyObjectIds() {
  test::TempDir tmp("attach_meta");
  const std::string rest = "mano_sides: [right]\ntask_id: '01'\nsubject_id: subject_1\n# a comment that stays\nrealsense:\n  serials: ['037522251142']\n"
                           "  width: 640\n  height: 480\nextrinsics: extrinsics_20231014.yaml\n";
  const fs::path flow = tmp.path() / "flow.yaml";
  test::writeText(flow, "num_frames: 8\nobject_ids: [G01_1, G02_4]  # the objects\n" + rest);
  io::rewriteObjectIds(flow, {"G01_1", "G02_4", "mine"});
  QCOMPARE(test::readText(flow), "num_frames: 8\nobject_ids: [G01_1, G02_4, mine]  # the objects\n" + rest);
  const fs::path block = tmp.path() / "block.yaml";
  test::writeText(block, "num_frames: 8\nobject_ids:\n  - G01_1\n" + rest);
  io::rewriteObjectIds(block, {"G01_1", "mine"});
  QCOMPARE(test::readText(block), "num_frames: 8\nobject_ids:\n  - G01_1\n  - mine\n" + rest);
  QCOMPARE(io::readMetaYaml(block).rs_serials, std::vector<std::string>{"037522251142"});  // leading zero kept
  const fs::path odd = tmp.path() / "odd.yaml";
  test::writeText(odd, "num_frames: 8\nobject_ids: G01_1\n" + rest);
  QVERIFY(failure([&] { io::rewriteObjectIds(odd, {"G01_1", "mine"}); }).contains("change it by hand"));
  // CRLF stays CRLF; an id YAML would read as a number or a boolean is quoted.
  const fs::path crlf = tmp.path() / "crlf.yaml";
  test::writeText(crlf, "num_frames: 8\r\nobject_ids: [G01_1]\r\nmano_sides: [right]\r\nrealsense:\r\n  serials: ['1']\r\n  width: 640\r\n"
                        "  height: 480\r\nextrinsics: e.yaml\r\n");
  io::rewriteObjectIds(crlf, {"G01_1", "0012", "yes"});
  QVERIFY2(test::readText(crlf).starts_with("num_frames: 8\r\nobject_ids: [G01_1, '0012', 'yes']\r\nmano_sides"), test::readText(crlf).c_str());
  QCOMPARE(io::readMetaYaml(crlf).object_ids, (std::vector<std::string>{"G01_1", "0012", "yes"}));
  QCOMPARE(test::readText(odd), "num_frames: 8\nobject_ids: G01_1\n" + rest);
}

void TestObjectAttach::attachesAMillimetreMeshInMetres() {
  test::TempDir tmp("attach_mm");
  const fs::path seq = freshSequence(tmp);
  const auto before = *io::loadSequence(seq).sequence;
  const std::string metaBefore = test::readText(seq / "meta.yaml");
  const auto mesh = test::writeBoxObj(tmp.path() / "case.obj", 120, 60, 40);  // millimetres
  auto record = objects::recordForMesh(mesh, "case_1", "case", objects::Units::Millimetres);
  const auto done = objects::attachObject(before, record);
  QVERIFY(fs::exists(done.meta_backup));
  QCOMPARE(test::readText(done.meta_backup), metaBefore);
  const auto after = io::loadSequence(seq);
  QVERIFY(after.sequence);
  QCOMPARE(after.sequence->objects.size(), before.objects.size() + 1);
  QCOMPARE(after.sequence->objects.back().id, std::string("case_1"));
  const auto m = io::loadMesh(after.sequence->objects.back().cleaned_mesh);
  Eigen::Vector3f lo = m.vertices.front(), hi = lo;
  for (const auto& v : m.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  QVERIFY2(((hi - lo) - Eigen::Vector3f(0.12f, 0.06f, 0.04f)).norm() < 1e-5, qPrintable(QString::number((hi - lo).x())));
  QVERIFY(fs::exists(after.sequence->objects.back().textured_mesh));
  for (const auto& p : after.problems) QVERIFY2(p.message.find("case_1") == std::string::npos, p.message.c_str());
}

void TestObjectAttach::refusesWhatItCannotDo() {
  test::TempDir tmp("attach_bad");
  const fs::path seq = freshSequence(tmp);
  const auto s = *io::loadSequence(seq).sequence;
  const std::string metaBefore = test::readText(seq / "meta.yaml");
  objects::ObjectRecord again;
  again.id = s.objects[0].id;
  QVERIFY(failure([&] { objects::attachObject(s, again); }).contains("already one of its objects"));
  objects::ObjectRecord missing;
  missing.id = "ghost";
  missing.cleaned_mesh = tmp.path() / "nowhere.obj";
  QVERIFY(failure([&] { objects::attachObject(s, missing); }).contains("nowhere.obj"));
  QCOMPARE(test::readText(seq / "meta.yaml"), metaBefore);
  // synth_clean holds 3 objects: one more is the most.
  const auto box = test::writeBoxObj(tmp.path() / "b.obj", 0.05, 0.05, 0.05);
  objects::attachObject(s, objects::recordForMesh(box, "fourth", "fourth", objects::Units::Metres));
  const auto four = *io::loadSequence(seq).sequence;
  QCOMPARE(four.objects.size(), std::size_t{4});
  QVERIFY(failure([&] { objects::attachObject(four, objects::recordForMesh(box, "fifth", "fifth", objects::Units::Metres)); })
              .contains("already holds 4 objects"));
}

// The texture was copied to the fixed name textured_mesh_0.png.part, following a link planted
// there: whatever the link named was overwritten with the texture.
void TestObjectAttach::textureCopyIsAtomic() {
  test::TempDir tmp("attach_tex");
  const fs::path seq = freshSequence(tmp);
  const auto s = *io::loadSequence(seq).sequence;
  const auto mesh = writeTexturedObj(tmp.path() / "reg", "tex.png");
  test::writeText(tmp.path() / "reg/tex.png", "texture bytes");
  const fs::path victim = tmp.path() / "victim.txt";
  test::writeText(victim, "precious");
  const fs::path models = s.modelsDir() / "tex_1";
  fs::create_directories(models);
  fs::create_symlink(victim, models / "textured_mesh_0.png.part");
  objects::attachObject(s, objects::recordForMesh(mesh, "tex_1", "tex", objects::Units::Metres));
  QCOMPARE(test::readText(victim), std::string("precious"));
  QCOMPARE(test::readText(models / "textured_mesh_0.png"), std::string("texture bytes"));
  QVERIFY(!fs::is_symlink(models / "textured_mesh_0.png"));
}

// A registered mesh whose .mtl names ../secret.png: the secret is not copied into the recording.
void TestObjectAttach::textureOutsideTheModelIsNotCopied() {
  test::TempDir tmp("attach_secret");
  const fs::path seq = freshSequence(tmp);
  const auto s = *io::loadSequence(seq).sequence;
  test::writeText(tmp.path() / "secret.png", "secret");
  const auto mesh = writeTexturedObj(tmp.path() / "reg", "../secret.png");
  const auto done = objects::attachObject(s, objects::recordForMesh(mesh, "sec_1", "sec", objects::Units::Metres));
  const fs::path models = s.modelsDir() / "sec_1";
  QVERIFY(fs::exists(models / "cleaned_mesh_10000.obj"));
  for (const auto& e : fs::directory_iterator(models))
    QVERIFY2(e.path().extension() != ".png", e.path().c_str());
  for (const auto& p : done.written) QVERIFY2(p.extension() != ".png", p.c_str());
}

void TestObjectAttach::cliAttach() {
  test::TempDir tmp("attach_cli");
  const fs::path seq = freshSequence(tmp);
  const QString registry = test::qs(tmp.path() / "objects.sqlite");
  const auto mesh = test::writeBoxObj(tmp.path() / "can.obj", 60, 60, 120);
  QCOMPARE(test::runCli({"objects", "add", test::qs(mesh), "--id", "can", "--name", "can", "--registry", registry}).exitCode, 0);
  const auto r = test::runCli({"objects", "attach", "can", test::qs(seq), "--registry", registry, "--json"});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  const auto j = nlohmann::json::parse(r.out.toStdString());
  QVERIFY(fs::exists(j["meta_backup"].get<std::string>()));
  QCOMPARE(io::readMetaYaml(seq / "meta.yaml").object_ids.back(), std::string("can"));
  const auto twice = test::runCli({"objects", "attach", "can", test::qs(seq), "--registry", registry});
  QCOMPARE(twice.exitCode, 2);
  QVERIFY2(twice.err.contains("meta.yaml") && twice.err.contains("already"), qPrintable(twice.err));
  const auto notSeq = test::runCli({"objects", "attach", "can", test::qs(tmp.path()), "--registry", registry});
  QCOMPARE(notSeq.exitCode, 2);
}

QTEST_GUILESS_MAIN(TestObjectAttach)
#include "test_object_attach.moc"
