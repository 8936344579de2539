#pragma once
// A stage's user-visible parameters declared once: each is a field of the stage's own params
// struct, bound by pointer to member with its key, label, unit, range and help. The struct's
// initial value is the default. The spec table (stage_params.h) that the pipeline panel's form
// and `--param` checking read, the values a run uses and what run.json records all come from
// these lists, so a new parameter is one line here and one field in its struct.
#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

#include "pipeline/stage_params.h"

namespace hocap::hands {
struct TrajectoryParams;
struct FitParams;
}  // namespace hocap::hands
namespace hocap::objects {
struct TrackerParams;
}
namespace hocap::joint {
struct JointParams;
}

namespace hocap::pipeline {

template <typename P>
struct ParamField {
  const char* key;    // "smoothness": STAGE.KEY on the command line, the key in run.json
  const char* label;  // the panel's field label
  const char* unit;   // "", "m", "deg", ...
  double min, max;    // the accepted range, inclusive
  const char* help;   // one line: what it changes
  std::variant<double P::*, int P::*> member;
};

// hand-fit's settings that are not the fitter's: the window pass (also `--hand-window`, which
// sets its starting value) and the weight of a joint the annotator holds.
struct HandFitStageParams {
  int window = 0;
  double held_joint_weight = 20.0;
};

const std::vector<ParamField<hands::TrajectoryParams>>& handTriangulateFields();
const std::vector<ParamField<objects::TrackerParams>>& objectTrackFields();
const std::vector<ParamField<hands::FitParams>>& handFitFields();
const std::vector<ParamField<HandFitStageParams>>& handFitStageFields();
const std::vector<ParamField<joint::JointParams>>& jointFields();

// Each field of `params` from the run's override of stage.key (checked as --param checks it),
// else left as it is; every field's value as used goes into `recorded` (run.json's parameters).
template <typename P>
void applyParams(const StageContext& ctx, const std::string& stage, const std::vector<ParamField<P>>& fields, P& params, nlohmann::json& recorded) {
  for (const auto& f : fields)
    std::visit(
        [&](auto member) {
          params.*member = paramOr(ctx, stage, f.key, params.*member);
          recorded[f.key] = params.*member;
        },
        f.member);
}

}  // namespace hocap::pipeline
