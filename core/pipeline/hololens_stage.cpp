// Stage `hololens`: not in this version yet (makeStage reports it as unavailable).
#include "pipeline/stages.h"

namespace hocap::pipeline {

std::unique_ptr<Stage> makeHololensStage() { return nullptr; }

}  // namespace hocap::pipeline
