# core/pipeline: stages over frame ranges, progress and cancellation, provenance, quality.
target_sources(hocap_core PRIVATE
  annotation_scene.cpp
  constraints.cpp
  frame_range.cpp
  hand_calibrate_stage.cpp
  hand_detect_import_stage.cpp
  hand_detect_live.cpp
  hand_fit_stage.cpp
  hand_joints.cpp
  hand_landmarks.cpp
  hand_triangulate_stage.cpp
  hololens_stage.cpp
  joint_stage.cpp
  labels_stage.cpp
  object_cloud.cpp
  object_init_stage.cpp
  object_track_stage.cpp
  pipeline_job.cpp
  quality.cpp
  result_arrays.cpp
  runner.cpp
  segment_builtin.cpp
  segment_import_stage.cpp
  segment_worker.cpp
  stage_params.cpp
  stage_outputs.cpp
)
