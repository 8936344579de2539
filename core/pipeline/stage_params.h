#pragma once
// The parameters a user may change per stage (the pipeline panel's fields, `hocap run --param
// STAGE.KEY=VALUE`), with the reference defaults. A run's overrides travel in
// StageContext::params as {"<stage>": {"<key>": value}}; a stage reads them through paramOr,
// so the GUI and the CLI give the same results for the same overrides, and run.json records
// the values used.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace hocap::pipeline {

struct StageContext;

struct ParamSpec {
  std::string stage;   // "object-track"
  std::string key;     // "smoothness"
  std::string label;   // "Smoothness weight (lambda1)"
  std::string unit;    // "", "m", "mm", "px", ...
  nlohmann::json value;  // the reference default: a number, an integer or a string
  double min = 0, max = 0;            // numbers: the accepted range (inclusive)
  std::vector<std::string> choices;   // strings: the accepted values
  std::string help;    // one line: what it changes
};

// Every stage's user-visible parameters, in pipeline order.
const std::vector<ParamSpec>& stageParamSpecs();
// The specs of one stage (empty for a stage without any).
std::vector<ParamSpec> stageParamSpecs(const std::string& stage);

// "object-track.smoothness=0.01" into params; throws std::invalid_argument naming the unknown
// stage or key, or the value out of range / not one of the choices.
void parseParamAssignment(const std::string& text, nlohmann::json& params);
// Checks a whole overrides document the same way (the GUI's before a run).
void validateParams(const nlohmann::json& params);

// The override of ctx.params[stage][key], else `fallback`: the stage's own default, which is the
// spec's (test_stage_params checks they agree). A value of the wrong type throws std::invalid_argument.
double paramOr(const StageContext& ctx, const std::string& stage, const std::string& key, double fallback);
int paramOr(const StageContext& ctx, const std::string& stage, const std::string& key, int fallback);
std::string paramOr(const StageContext& ctx, const std::string& stage, const std::string& key, const std::string& fallback);

}  // namespace hocap::pipeline
