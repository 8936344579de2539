// The user-visible stage parameters: `STAGE.KEY=VALUE` parsing, the errors that name what is
// wrong, paramOr's override-or-default, and the specs' defaults being the code's own (so a run
// without overrides is the reference run).
#include <QtTest>

#include "hands/mano_fitter.h"
#include "hands/trajectory.h"
#include "joint/joint_refiner.h"
#include "objects/sdf_tracker.h"
#include "pipeline/stage.h"
#include "pipeline/stage_params.h"

using namespace hocap;
using pipeline::parseParamAssignment;

class TestStageParams : public QObject {
  Q_OBJECT
 private slots:
  void parsesAssignments();
  void errorsNameTheProblem();
  void validatesDocuments();
  void paramOrOverridesOrFallsBack();
  void defaultsAreTheCodes();
};

namespace {

// The message of the std::invalid_argument `f` throws, empty if it does not.
template <typename F>
std::string errorOf(F f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return {};
}

double specDefault(const std::string& stage, const std::string& key) {
  for (const auto& s : pipeline::stageParamSpecs(stage))
    if (s.key == key) return s.value.get<double>();
  qWarning("no spec %s.%s", stage.c_str(), key.c_str());
  return std::nan("");
}

}  // namespace

void TestStageParams::parsesAssignments() {
  nlohmann::json p = nlohmann::json::object();
  parseParamAssignment("object-track.smoothness=0.01", p);
  parseParamAssignment("object-track.huber_m=0", p);
  parseParamAssignment("object-track.iterations_per_band=12", p);
  parseParamAssignment("hand-fit.smoothness=1e-2", p);
  QCOMPARE(p["object-track"]["smoothness"].get<double>(), 0.01);
  QCOMPARE(p["object-track"]["huber_m"].get<double>(), 0.0);
  QVERIFY(p["object-track"]["iterations_per_band"].is_number_integer());
  QCOMPARE(p["object-track"]["iterations_per_band"].get<int>(), 12);
  QCOMPARE(p["hand-fit"]["smoothness"].get<double>(), 0.01);
  parseParamAssignment("object-track.smoothness=0.5", p);  // the last assignment wins
  QCOMPARE(p["object-track"]["smoothness"].get<double>(), 0.5);
  QCOMPARE(pipeline::stageParamSpecs("segment").size(), std::size_t{0});
  QVERIFY(!pipeline::stageParamSpecs("object-track").empty());
}

void TestStageParams::errorsNameTheProblem() {
  nlohmann::json p = nlohmann::json::object();
  auto err = [&](const std::string& text) { return errorOf([&] { parseParamAssignment(text, p); }); };
  QVERIFY(err("teleport.speed=1").find("teleport") != std::string::npos);
  QVERIFY(err("object-track.smoothnes=1").find("smoothnes") != std::string::npos);
  QVERIFY(err("object-track.smoothnes=1").find("smoothness") != std::string::npos);  // lists the known keys
  QVERIFY(err("object-track.smoothness=abc").find("abc") != std::string::npos);
  QVERIFY(err("object-track.smoothness=0.01x").find("not a number") != std::string::npos);
  QVERIFY(err("object-track.smoothness=-1").find("must be in") != std::string::npos);
  QVERIFY(err("object-track.smoothness=nan").find("must be in") != std::string::npos);
  QVERIFY(err("object-track.iterations_per_band=2.5").find("integer") != std::string::npos);
  for (const char* bad : {"object-track", "object-track.smoothness", "smoothness=1", "object-track.=1", ".smoothness=1", "object-track.smoothness="})
    QVERIFY2(err(bad).find(bad) != std::string::npos, bad);
  QVERIFY(p.empty());  // nothing half-parsed was kept
}

void TestStageParams::validatesDocuments() {
  pipeline::validateParams(nlohmann::json::object());
  pipeline::validateParams({{"object-track", {{"smoothness", 0.1}, {"iterations_per_band", 4}}}, {"joint", {{"iterations", 2}}}});
  QVERIFY(errorOf([] { pipeline::validateParams({{"object-track", {{"smoothness", "a lot"}}}}); }).find("object-track.smoothness") != std::string::npos);
  QVERIFY(errorOf([] { pipeline::validateParams({{"object-track", {{"huber", 0.1}}}}); }).find("huber") != std::string::npos);
  QVERIFY(errorOf([] { pipeline::validateParams({{"hand-fit", {{"max_iterations", 0}}}}); }).find("hand-fit.max_iterations") != std::string::npos);
  QVERIFY(!errorOf([] { pipeline::validateParams({{"object-track", 3}}); }).empty());
  QVERIFY(!errorOf([] { pipeline::validateParams(nlohmann::json::array()); }).empty());
}

void TestStageParams::paramOrOverridesOrFallsBack() {
  pipeline::StageContext ctx;
  QCOMPARE(pipeline::paramOr(ctx, "object-track", "smoothness", 1e-3), 1e-3);
  QCOMPARE(pipeline::paramOr(ctx, "object-track", "iterations_per_band", 8), 8);
  parseParamAssignment("object-track.smoothness=0.02", ctx.params);
  parseParamAssignment("object-track.iterations_per_band=3", ctx.params);
  QCOMPARE(pipeline::paramOr(ctx, "object-track", "smoothness", 1e-3), 0.02);
  QCOMPARE(pipeline::paramOr(ctx, "object-track", "iterations_per_band", 8), 3);
  QCOMPARE(pipeline::paramOr(ctx, "object-track", "huber_m", 0.004), 0.004);  // not overridden
  QCOMPARE(pipeline::paramOr(ctx, "hand-fit", "smoothness", 1e-3), 1e-3);      // another stage's key
  QCOMPARE(pipeline::paramOr(ctx, "x", "y", std::string("z")), std::string("z"));
  ctx.params["object-track"]["smoothness"] = "high";  // a GUI document that skipped validateParams
  QVERIFY_THROWS_EXCEPTION(std::invalid_argument, pipeline::paramOr(ctx, "object-track", "smoothness", 1e-3));
}

void TestStageParams::defaultsAreTheCodes() {
  const objects::TrackerParams t;
  QCOMPARE(specDefault("object-track", "smoothness"), t.smoothness);
  QCOMPARE(specDefault("object-track", "huber_m"), t.huber_m);
  QCOMPARE(specDefault("object-track", "iterations_per_band"), double(t.iterations_per_band));
  QCOMPARE(specDefault("object-track", "prior_weight"), t.prior_weight);
  QCOMPARE(specDefault("object-track", "prior_gate_deg"), t.prior_gate_deg);
  const hands::FitParams h;
  QCOMPARE(specDefault("hand-fit", "smoothness"), h.smoothness);
  QCOMPARE(specDefault("hand-fit", "pose_prior"), h.pose_prior);
  QCOMPARE(specDefault("hand-fit", "max_iterations"), double(h.max_iterations));
  QCOMPARE(specDefault("hand-fit", "surface_huber"), h.surface_huber);
  QCOMPARE(specDefault("hand-fit", "window"), 0.0);
  const joint::JointParams j;
  QCOMPARE(specDefault("joint", "smooth_rotation"), j.smooth_rotation);
  QCOMPARE(specDefault("joint", "smooth_translation"), j.smooth_translation);
  QCOMPARE(specDefault("joint", "huber_m"), j.huber_m);
  QCOMPARE(specDefault("joint", "rounds"), double(j.rounds));
  QCOMPARE(specDefault("joint", "iterations"), double(j.iterations));
  const hands::TrajectoryParams tr;
  QCOMPARE(specDefault("hand-triangulate", "smoothing"), tr.smoothing);
  QCOMPARE(specDefault("hand-triangulate", "noise_m"), tr.noise_m);
  // Every default passes its own validation, and the specs come in pipeline order.
  for (const auto& s : pipeline::stageParamSpecs()) {
    nlohmann::json p{{s.stage, {{s.key, s.value}}}};
    pipeline::validateParams(p);
    QVERIFY2(!s.label.empty() && !s.help.empty(), s.key.c_str());
  }
}

QTEST_GUILESS_MAIN(TestStageParams)
#include "test_stage_params.moc"
