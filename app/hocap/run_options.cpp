#include "run_options.h"

#include "pipeline/stage_params.h"

namespace hocap::cli {

void addRunRequestOptions(CLI::App* cmd, pipeline::RunRequest& r, std::vector<std::string>& params) {
  cmd->add_flag("--redetect", r.redetect, "re-run detectors even where imported results exist");
  cmd->add_option("--mano-dir", r.mano_dir, "folder holding MANO_RIGHT.pkl and MANO_LEFT.pkl");
  cmd->add_flag("--overwrite", r.overwrite, "let the labels stage replace existing annotations (old ones go to backup)");
  cmd->add_option("--hand-window", r.hand_window,
                  "hand-fit: after the keypoint pass, fit each frame again tied to the mean pose of +-N frames (off by default: "
                  "the triangulated joints are already spline-smoothed)")
      ->check(CLI::Range(0, 30));
  cmd->add_option("--masks", r.masks, "masks the stages after segment read: auto (sam2/ if it exists, else studio/), sam2 or studio")
      ->check(CLI::IsMember({"auto", "sam2", "studio"}));
  cmd->add_option("--worker", r.workers,
                  "KIND=COMMAND: a lab's own segmenter, pose_estimator or hand_landmarker speaking the external-worker "
                  "protocol (README.md) does that stage's job; repeatable");
  cmd->add_option("--worker-timeout", r.worker_timeout_s, "seconds a worker may take per request before it is killed and restarted")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--param", params,
                  "STAGE.KEY=VALUE: a stage parameter other than its default (e.g. object-track.smoothness=0.01); repeatable; "
                  "run.json records the values used");
  cmd->add_option("--registry", r.registry, "the object registry whose symmetries pose fusion uses (default: $HOCAP_REGISTRY, else the user's)");
}

void applyParams(const std::vector<std::string>& params, pipeline::RunRequest& r) {
  for (const auto& p : params) {
    try {
      pipeline::parseParamAssignment(p, r.params);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--param ") + e.what());
    }
  }
}

}  // namespace hocap::cli
