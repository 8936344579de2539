// Validation label sets: seeded, stratified sampling across recordings and views; the labels
// stored in the registry's SQLite file; export to and import from `hocap eval --labels`; two
// annotators' agreement; and simulated annotators on every image of the annotated fixture,
// through the CLI as a lab would run it: exact clicks reproduce the ground-truth error table
// exactly, and clicks with 1 px of noise reproduce it within 0.3 px once the noise is taken
// out (a click error adds in quadrature: rms^2 = rms_truth^2 + 2 sigma^2; on these synthetic
// errors of about 1 px the raw mean itself moves by more than the noise's share).
#include <QtTest>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "eval/annotation_sets.h"
#include "eval/label_store.h"
#include "eval/object_keypoints.h"
#include "eval/reference_2d.h"
#include "io/format_error.h"
#include "io/mesh_io.h"
#include "io/sequence.h"
#include "objects/object_registry.h"
#include "test_support.h"

using namespace hocap;
namespace fs = std::filesystem;

class TestLabelStore : public QObject {
  Q_OBJECT
 private slots:
  void samplingIsSeededAndStratified();
  void labelsRoundTripThroughTheJson();
  void hostileLabelFilesRefused();
  void simulatedAnnotatorReproducesTheTruthTable();
};

namespace {

io::Sequence load(const fs::path& folder) { return *io::loadSequence(folder).sequence; }
fs::path annotated() { return test::sequenceIn(fs::path(HOCAP_TEST_DATA) / "annotated_a"); }
fs::path clean() { return test::sequenceIn(fs::path(HOCAP_TEST_DATA) / "synth_clean"); }

// What a careful annotator clicks: the truth's projection, off by N(0, sigma) px per axis.
void labelLikeAPerson(eval::LabelStore& store, const std::string& set, const io::Sequence& seq, const std::string& who, double sigma,
                      std::uint64_t seed) {
  std::vector<std::vector<Eigen::Vector3d>> keypoints;
  for (const auto& obj : seq.objects) keypoints.push_back(eval::objectKeypoints(obj.cleaned_mesh, io::loadMesh(obj.cleaned_mesh)));
  const auto truth = eval::referenceFromGroundTruth(seq, eval::readGroundTruthSet(seq), keypoints);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0, sigma);
  for (const auto& img : store.images(set)) {
    for (const auto& ref : truth.images) {
      if (seq.realsense[static_cast<std::size_t>(ref.view)].serial != img.serial || ref.frame != img.frame) continue;
      for (std::size_t k = 0; k < ref.objects.size(); ++k)
        for (std::size_t i = 0; i < ref.objects[k].size(); ++i)
          if (ref.objects[k][i])
            store.setLabel(set, img.index, who, {eval::objectTarget(seq.objects[k].id, static_cast<int>(i)), *ref.objects[k][i] + Eigen::Vector2d(noise(rng), noise(rng)), 1.0});
      for (int s = 0; s < 2; ++s)
        for (std::size_t j = 0; j < ref.hands[static_cast<std::size_t>(s)].size(); ++j)
          if (const auto& p = ref.hands[static_cast<std::size_t>(s)][j])
            store.setLabel(set, img.index, who, {eval::handTarget(s, static_cast<int>(j)), *p + Eigen::Vector2d(noise(rng), noise(rng)), 1.0});
    }
  }
}

nlohmann::json evalJson(const QStringList& args) {
  const auto r = test::runCli(QStringList{"eval"} + args + QStringList{"--json"});
  if (r.exitCode != 0) qWarning("%s", qPrintable(r.err));
  return r.exitCode == 0 ? nlohmann::json::parse(r.out.toStdString()) : nlohmann::json();
}

}  // namespace

void TestLabelStore::samplingIsSeededAndStratified() {
  const auto a = load(annotated()), c = load(clean());
  const std::vector<const io::Sequence*> both{&a, &c};
  const auto images = eval::sampleLabelImages(both, 100, 42);
  QCOMPARE(images.size(), std::size_t{100});
  QCOMPARE(eval::sampleLabelImages(both, 100, 42), images);  // the seed decides
  QVERIFY(eval::sampleLabelImages(both, 100, 43) != images);
  std::map<std::pair<std::string, std::string>, int> perCell;
  std::set<std::tuple<std::string, std::string, int>> distinct;
  for (const auto& i : images) {
    ++perCell[{i.sequence, i.serial}];
    distinct.insert({i.sequence, i.serial, i.frame});
  }
  // Every recording and view is represented, evenly (100 over 16 cells: 6 or 7 each).
  QCOMPARE(perCell.size(), a.realsense.size() + c.realsense.size());
  for (const auto& [cell, n] : perCell) QVERIFY2(n == 6 || n == 7, qPrintable(QString::number(n)));
  QCOMPARE(distinct.size(), images.size());  // no image twice
  for (std::size_t i = 0; i < images.size(); ++i) QCOMPARE(images[i].index, static_cast<int>(i));
  // More than there are: every image once.
  QCOMPARE(eval::sampleLabelImages({&c}, 10000, 1).size(), c.realsense.size() * static_cast<std::size_t>(c.numFrames()));
}

void TestLabelStore::labelsRoundTripThroughTheJson() {
  test::TempDir tmp("labels_roundtrip");
  objects::ObjectRegistry reg(tmp.path() / "objects.sqlite");
  eval::LabelStore store(reg);
  const auto s = load(clean());
  store.createSet("v1", 3, eval::sampleLabelImages({&s}, 12, 3));
  QVERIFY_THROWS_EXCEPTION(objects::RegistryError, store.createSet("v1", 3, {}));
  const auto images = store.images("v1");
  QCOMPARE(images.size(), std::size_t{12});
  store.setLabel("v1", 0, "ann", {eval::handTarget(0, 8), Eigen::Vector2d(100.5, 200.25), 2.0});
  store.setLabel("v1", 0, "ann", {eval::objectTarget(s.objects[0].id, 1), std::nullopt, 2.0});  // not visible
  store.setLabel("v1", 1, "ann", {eval::objectTarget(s.objects[1].id, 0), Eigen::Vector2d(10, 20), 1.0});
  const std::vector<std::vector<Eigen::Vector3d>> kp(s.objects.size(), std::vector<Eigen::Vector3d>(3, Eigen::Vector3d::Zero()));
  const auto j = store.exportJson("v1", s, "ann", kp);
  QCOMPARE(j["images"].size(), std::size_t{12});
  QCOMPARE(j["images"][0]["right"][8], nlohmann::json({100.5, 200.25}));
  QVERIFY(j["images"][0]["objects"][s.objects[0].id][1].is_null());
  const fs::path file = tmp.path() / "labels.json";
  test::writeText(file, j.dump());
  QCOMPARE(store.importJson("v1", s, "other", file), 2);  // the two placed points
  QCOMPARE(store.labels("v1", 0, "other").size(), std::size_t{1});
  QVERIFY(store.finishedImages("v1", "other").count(0));  // an imported image counts as finished
  const auto agree = store.agreement("v1", "ann", "other");
  QCOMPARE(agree.common_targets, 2);
  QCOMPARE(agree.mean_px, 0.0);
  QCOMPARE(agree.visibility_disagreements, 0);
  const auto sets = store.sets();
  QCOMPARE(sets.size(), std::size_t{1});
  QCOMPARE(sets[0].labelled_images, 2);
  QCOMPARE(sets[0].annotators, (std::vector<std::string>{"ann", "other"}));
  // An image that is not in the set: nothing is stored, and the file is named.
  test::writeText(file, R"({"images": [{"serial": ")" + s.realsense[0].serial + R"(", "frame": 9999, "right": [[1, 2]]}]})");
  try {
    store.importJson("v1", s, "third", file);
    QFAIL("no error");
  } catch (const io::FormatError& e) {
    QVERIFY2(QString(e.what()).contains("labels.json") && QString(e.what()).contains("9999"), e.what());
  }
  QVERIFY(store.labels("v1", 0, "third").empty());
  QVERIFY_THROWS_EXCEPTION(objects::RegistryError, store.images("nope"));
}

// A labels JSON from elsewhere: a frame 2^32 + f was read as frame f (get<int> wraps), an
// object the recording does not have was stored as a target; both must be refused, by the
// import and by `hocap eval --labels`, naming the file and storing nothing.
void TestLabelStore::hostileLabelFilesRefused() {
  test::TempDir tmp("labels_hostile");
  objects::ObjectRegistry reg(tmp.path() / "objects.sqlite");
  eval::LabelStore store(reg);
  const auto s = load(clean());
  store.createSet("v1", 3, eval::sampleLabelImages({&s}, 4, 3));
  const auto img = store.images("v1").at(0);
  const fs::path file = tmp.path() / "labels.json";
  const std::string serial = R"({"images": [{"serial": ")" + img.serial + R"(", "frame": )";
  const std::string wrapped = std::to_string((std::int64_t{1} << 32) + img.frame);
  const std::vector<std::pair<std::string, std::string>> cases{
      {serial + wrapped + R"(, "right": [[1, 2]]}]})", "frame"},
      {serial + std::to_string(img.frame) + R"(, "objects": {"not_an_object": [[1, 2]]}}]})", "not_an_object"},
      {serial + std::to_string(img.frame) + R"(, "objects": {")" + s.objects[0].id + R"(": 7}}]})", "expected a list"},
      {serial + std::to_string(img.frame) + R"(, "right": [[1, 1e400]]}]})", "1e400"},
      {R"({"images": )" + std::string(100000, '[') + std::string(100000, ']') + "}", "nests deeper"}};
  for (const auto& [text, words] : cases) {
    test::writeText(file, text);
    try {
      store.importJson("v1", s, "hostile", file);
      QFAIL(qPrintable(QString::fromStdString("imported: " + text.substr(0, 120))));
    } catch (const io::FormatError& e) {
      QCOMPARE(e.file(), file);
      QVERIFY2(QString(e.what()).contains(QString::fromStdString(words)), e.what());
    }
    QVERIFY(store.labels("v1", img.index, "hostile").empty());
  }
  // hocap eval's reader: the wrapped frame is not frame f either.
  test::writeText(file, serial + wrapped + R"(, "right": null}]})");
  const std::vector<std::vector<Eigen::Vector3d>> kp(s.objects.size(), std::vector<Eigen::Vector3d>(3, Eigen::Vector3d::Zero()));
  QVERIFY_THROWS_EXCEPTION(io::FormatError, eval::readValidationLabels(file, s, kp));
  test::writeText(file, serial + std::to_string(img.frame) + R"(, "right": null}], "object_keypoints": {")" + s.objects[0].id +
                            R"(": [[0, "x", 0]]}})");
  QVERIFY_THROWS_EXCEPTION(io::FormatError, eval::readValidationLabels(file, s, kp));
}

void TestLabelStore::simulatedAnnotatorReproducesTheTruthTable() {
  test::TempDir tmp("labels_simulated");
  const QString registry = test::qs(tmp.path() / "objects.sqlite");
  const auto seq = load(annotated());
  const int all = static_cast<int>(seq.realsense.size()) * seq.numFrames();
  const auto sampled = test::runCli({"labels", "sample", test::qs(annotated()), "--name", "val", "--count", QString::number(all), "--seed", "7",
                                     "--registry", registry});
  QVERIFY2(sampled.exitCode == 0, qPrintable(sampled.err));
  {
    objects::ObjectRegistry reg(tmp.path() / "objects.sqlite");
    eval::LabelStore store(reg);
    labelLikeAPerson(store, "val", seq, "exact", 0.0, 0);
    labelLikeAPerson(store, "val", seq, "sim1", 1.0, 1);
    labelLikeAPerson(store, "val", seq, "sim2", 1.0, 2);
  }
  const auto tableOf = [&](const char* annotator) {
    const fs::path file = tmp.path() / (std::string(annotator) + ".json");
    const auto exported = test::runCli({"labels", "export", "val", test::qs(annotated()), "--annotator", annotator, "--out", test::qs(file), "--registry", registry});
    if (exported.exitCode != 0) qWarning("%s", qPrintable(exported.err));
    return evalJson({test::qs(annotated()), "--labels", test::qs(file)});
  };
  const auto exact = tableOf("exact"), noisy = tableOf("sim1");
  const auto truth = evalJson({test::qs(annotated())});
  QVERIFY(!exact.is_null() && !noisy.is_null() && !truth.is_null());
  const auto rms = [](const nlohmann::json& t) { return std::hypot(t["mean_px"].get<double>(), t["std_px"].get<double>()); };
  for (const char* stage : {"initial", "sdf", "joint"})
    for (const char* track : {"object", "left", "right"}) {
      const auto &e = exact["stages"][stage][track], &n = noisy["stages"][stage][track], &t = truth["stages"][stage][track];
      QCOMPARE(e["n"], t["n"]);  // the same points: every visible target labelled
      QVERIFY(std::abs(e["mean_px"].get<double>() - t["mean_px"].get<double>()) < 1e-6);
      const double corrected = std::sqrt(std::max(0.0, rms(n) * rms(n) - 2.0));
      qInfo("%-7s %-6s truth %.2f px (rms %.2f); 1 px annotator %.2f px (rms %.2f, %.2f without the click noise)", stage, track,
            t["mean_px"].get<double>(), rms(t), n["mean_px"].get<double>(), rms(n), corrected);
      QVERIFY2(std::abs(corrected - rms(t)) < 0.3, qPrintable(QString("%1 %2: %3 vs %4").arg(stage, track).arg(corrected).arg(rms(t))));
    }
  // Two annotators with 1 px noise each: their clicks differ by sqrt(2) px per axis, a mean
  // distance of sqrt(pi) ~ 1.77 px.
  const auto agree = test::runCli({"labels", "agreement", "val", "--annotators", "sim1", "sim2", "--json", "--registry", registry});
  QVERIFY2(agree.exitCode == 0, qPrintable(agree.err));
  const auto j = nlohmann::json::parse(agree.out.toStdString());
  qInfo("agreement: %.2f px over %d targets", j["mean_px"].get<double>(), j["common_targets"].get<int>());
  QVERIFY(std::abs(j["mean_px"].get<double>() - 1.77) < 0.15);
  QVERIFY(j["common_targets"].get<int>() > 1000);
  const auto list = test::runCli({"labels", "list", "--registry", registry});
  QVERIFY2(list.out.startsWith("val  ") && list.out.contains(QString("%1/%1 labelled  exact  sim1  sim2").arg(all)), qPrintable(list.out));
}

QTEST_GUILESS_MAIN(TestLabelStore)
#include "test_label_store.moc"
