#include "pipeline/stage_params.h"
#include "pipeline/stage_names.h"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "hands/mano_fitter.h"
#include "hands/trajectory.h"
#include "joint/joint_refiner.h"
#include "objects/sdf_tracker.h"
#include "pipeline/param_fields.h"
#include "pipeline/stage.h"

namespace hocap::pipeline {
namespace {

const ParamSpec* findSpec(const std::string& stage, const std::string& key) {
  for (const auto& s : stageParamSpecs())
    if (s.stage == stage && s.key == key) return &s;
  return nullptr;
}

std::string keysOf(const std::string& stage) {
  std::string keys;
  for (const auto& s : stageParamSpecs(stage)) keys += (keys.empty() ? "" : ", ") + s.key;
  return keys;
}

std::string stagesWithParams() {
  std::string stages;
  for (const auto& s : stageParamSpecs())
    if (stages.find(s.stage) == std::string::npos) stages += (stages.empty() ? "" : ", ") + s.stage;
  return stages;
}

// The spec of stage.key, or an error naming what is unknown and what would be known.
const ParamSpec& requireSpec(const std::string& where, const std::string& stage, const std::string& key) {
  if (stageParamSpecs(stage).empty())
    throw std::invalid_argument(where + ": no parameters for stage '" + stage + "' (stages with parameters: " + stagesWithParams() + ")");
  const ParamSpec* spec = findSpec(stage, key);
  if (!spec) throw std::invalid_argument(where + ": unknown parameter '" + key + "' of " + stage + " (known: " + keysOf(stage) + ")");
  return *spec;
}

std::string rangeText(const ParamSpec& s) {
  if (s.value.is_number_integer()) return std::to_string(static_cast<long>(s.min)) + ".." + std::to_string(static_cast<long>(s.max));
  nlohmann::json lo = s.min, hi = s.max;  // shortest round-trip text, not std::to_string's 6 digits
  return lo.dump() + ".." + hi.dump();
}

// A value for `spec` in the spec's own JSON type (integers stay integers), or an error naming it.
nlohmann::json checkedValue(const std::string& where, const ParamSpec& spec, const nlohmann::json& v) {
  if (!spec.choices.empty() || spec.value.is_string()) {
    if (!v.is_string()) throw std::invalid_argument(where + ": expected one of the choices of " + spec.stage + "." + spec.key);
    for (const auto& c : spec.choices)
      if (c == v.get<std::string>()) return v;
    std::string list;
    for (const auto& c : spec.choices) list += (list.empty() ? "" : ", ") + c;
    throw std::invalid_argument(where + ": '" + v.get<std::string>() + "' is not one of " + list);
  }
  if (!v.is_number()) throw std::invalid_argument(where + ": " + spec.stage + "." + spec.key + " takes a number");
  const double x = v.get<double>();
  if (spec.value.is_number_integer() && !v.is_number_integer() && x != std::floor(x))
    throw std::invalid_argument(where + ": " + spec.stage + "." + spec.key + " takes an integer");
  if (!std::isfinite(x) || x < spec.min || x > spec.max)
    throw std::invalid_argument(where + ": " + spec.stage + "." + spec.key + " must be in " + rangeText(spec));
  if (spec.value.is_number_integer()) return static_cast<int>(x);
  return x;
}

const nlohmann::json* overrideOf(const StageContext& ctx, const std::string& stage, const std::string& key) {
  if (!ctx.params.is_object()) return nullptr;
  const auto s = ctx.params.find(stage);
  if (s == ctx.params.end() || !s->is_object()) return nullptr;
  const auto k = s->find(key);
  return k == s->end() ? nullptr : &*k;
}

}  // namespace

const std::vector<ParamField<hands::TrajectoryParams>>& handTriangulateFields() {
  using P = hands::TrajectoryParams;
  static const std::vector<ParamField<P>> f{
      {"smoothing", "Trajectory smoothing (spline lambda)", "frames^3", 0, 1e4,
       "the most the joints' smoothing spline may smooth; higher removes more jitter and lags fast motion", &P::smoothing},
      {"noise_m", "Smoothing tolerance", "m", 0, 0.05, "how far (RMS) the smoothed joints may depart from the triangulated ones", &P::noise_m},
  };
  return f;
}

const std::vector<ParamField<objects::TrackerParams>>& objectTrackFields() {
  using P = objects::TrackerParams;
  static const std::vector<ParamField<P>> f{
      {"smoothness", "Smoothness weight (lambda1)", "", 0, 100,
       "pull of each frame's pose towards where the last two frames say it goes; higher rides over bad frames, lags changes of speed", &P::smoothness},
      {"huber_m", "Robust loss scale (Huber)", "m", 0, 0.05, "SDF residuals beyond it count linearly; 0 is plain least squares", &P::huber_m},
      {"iterations_per_band", "Iterations per band", "", 1, 200, "Levenberg-Marquardt iterations in each of the narrowing bands", &P::iterations_per_band},
      {"prior_weight", "Tie to the initial pose", "", 0, 100,
       "pull towards object-init's pose beyond the gate and along what the points cannot say; none within the gate", &P::prior_weight},
      {"prior_gate_deg", "Gate around the initial pose", "deg", 0, 180, "within it the depth alone decides; beyond it the tie stops flips into wrong minima",
       &P::prior_gate_deg},
  };
  return f;
}

const std::vector<ParamField<hands::FitParams>>& handFitFields() {
  using P = hands::FitParams;
  static const std::vector<ParamField<P>> f{
      {"smoothness", "Smoothness weight", "", 0, 100, "pull of each frame's MANO pose towards the previous frame's", &P::smoothness},
      {"pose_prior", "Pose prior (lambda2)", "", 0, 100, "pull of the PCA pose towards the mean hand", &P::pose_prior},
      {"max_iterations", "Keypoint-pass iterations", "", 1, 500, "Levenberg-Marquardt iterations of pass (a) from a warm start", &P::max_iterations},
      {"surface_huber", "Robust loss scale (surface)", "m", 1e-4, 0.05, "hand points farther from the surface than this weigh less", &P::surface_huber},
  };
  return f;
}

const std::vector<ParamField<HandFitStageParams>>& handFitStageFields() {
  using P = HandFitStageParams;
  static const std::vector<ParamField<P>> f{
      {"window", "Window pass radius", "", 0, 30, "frames each side of the window pass of (a); 0 = off (as --hand-window)", &P::window},
      {"held_joint_weight", "Weight of a held joint", "", 0, 1e4, "a joint dragged in 3D (constraints.json) against weight 1 of each triangulated joint",
       &P::held_joint_weight},
  };
  return f;
}

const std::vector<ParamField<joint::JointParams>>& jointFields() {
  using P = joint::JointParams;
  static const std::vector<ParamField<P>> f{
      {"smooth_rotation", "Smoothness of rotations", "", 0, 1e4, "pull of each frame's correction towards the previous frame's (rotation)", &P::smooth_rotation},
      {"smooth_translation", "Smoothness of translations", "", 0, 100, "pull of each frame's correction towards the previous frame's (translation)",
       &P::smooth_translation},
      {"huber_m", "Robust loss scale", "m", 0, 0.05, "residuals beyond it weigh less (both data terms)", &P::huber_m},
      {"rounds", "Rounds", "", 1, 20, "re-matchings of points and interpenetration candidates", &P::rounds},
      {"iterations", "Iterations per round", "", 1, 200, "Levenberg-Marquardt iterations in each round", &P::iterations},
      {"held_joint_weight", "Weight of a held joint", "", 0, 1e5, "a joint dragged in 3D (constraints.json), per mm^2, next to the hand surface term's 10",
       &P::held_joint},
  };
  return f;
}

namespace {
// The specs of one stage's fields, each default read from a default-made struct.
template <typename P>
void addSpecs(std::vector<ParamSpec>& out, const char* stage, const std::vector<ParamField<P>>& fields) {
  const P defaults{};
  for (const auto& f : fields) {
    ParamSpec s{stage, f.key, f.label, f.unit, nullptr, f.min, f.max, {}, f.help};
    std::visit([&](auto member) { s.value = defaults.*member; }, f.member);
    out.push_back(std::move(s));
  }
}
}  // namespace

const std::vector<ParamSpec>& stageParamSpecs() {
  // In pipeline order; the defaults are the structs' own, so a run without overrides is the
  // reference run.
  static const std::vector<ParamSpec> specs = [] {
    std::vector<ParamSpec> out;
    addSpecs(out, stage::kHandTriangulate, handTriangulateFields());
    addSpecs(out, stage::kObjectTrack, objectTrackFields());
    addSpecs(out, stage::kHandFit, handFitFields());
    addSpecs(out, stage::kHandFit, handFitStageFields());
    addSpecs(out, stage::kJoint, jointFields());
    return out;
  }();
  return specs;
}

std::vector<ParamSpec> stageParamSpecs(const std::string& stage) {
  std::vector<ParamSpec> out;
  for (const auto& s : stageParamSpecs())
    if (s.stage == stage) out.push_back(s);
  return out;
}

void parseParamAssignment(const std::string& text, nlohmann::json& params) {
  const auto eq = text.find('=');
  const auto dot = text.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq || dot == 0 || dot + 1 == eq || eq + 1 == text.size())
    throw std::invalid_argument(text + ": expected STAGE.KEY=VALUE, e.g. object-track.smoothness=0.01");
  const std::string stage = text.substr(0, dot), key = text.substr(dot + 1, eq - dot - 1), value = text.substr(eq + 1);
  const ParamSpec& spec = requireSpec(text, stage, key);
  nlohmann::json v;
  if (spec.value.is_string()) {
    v = value;
  } else {
    // strtod over the whole text: "0.01x" or "" is an error, not 0.01.
    char* end = nullptr;
    const double x = std::strtod(value.c_str(), &end);
    if (end != value.c_str() + value.size()) throw std::invalid_argument(text + ": '" + value + "' is not a number");
    v = x;
  }
  if (!params.is_object()) params = nlohmann::json::object();
  params[stage][key] = checkedValue(text, spec, v);
}

void validateParams(const nlohmann::json& params) {
  if (params.is_null()) return;
  if (!params.is_object()) throw std::invalid_argument("parameters: expected {\"stage\": {\"key\": value}}");
  for (const auto& [stage, keys] : params.items()) {
    if (!keys.is_object()) throw std::invalid_argument("parameters of " + stage + ": expected {\"key\": value}");
    for (const auto& [key, value] : keys.items()) {
      const std::string where = stage + "." + key;
      checkedValue(where, requireSpec(where, stage, key), value);
    }
  }
}

double paramOr(const StageContext& ctx, const std::string& stage, const std::string& key, double fallback) {
  const auto* v = overrideOf(ctx, stage, key);
  if (!v) return fallback;
  if (!v->is_number()) throw std::invalid_argument(stage + "." + key + ": takes a number, got " + v->dump());
  return v->get<double>();
}

int paramOr(const StageContext& ctx, const std::string& stage, const std::string& key, int fallback) {
  const auto* v = overrideOf(ctx, stage, key);
  if (!v) return fallback;
  if (!v->is_number() || v->get<double>() != std::floor(v->get<double>()))
    throw std::invalid_argument(stage + "." + key + ": takes an integer, got " + v->dump());
  return static_cast<int>(v->get<double>());
}

std::string paramOr(const StageContext& ctx, const std::string& stage, const std::string& key, const std::string& fallback) {
  const auto* v = overrideOf(ctx, stage, key);
  if (!v) return fallback;
  if (!v->is_string()) throw std::invalid_argument(stage + "." + key + ": takes a string, got " + v->dump());
  return v->get<std::string>();
}

}  // namespace hocap::pipeline
