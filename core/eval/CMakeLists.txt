# core/eval: evaluation against ground truth and the report.
target_sources(hocap_core PRIVATE
  annotation_compare.cpp
  annotation_sets.cpp
  calibration_check.cpp
  errors_2d.cpp
  hand_metrics.cpp
  html_text.cpp
  label_store.cpp
  labelling_session.cpp
  labelling_targets.cpp
  object_keypoints.cpp
  penetration.cpp
  plot.cpp
  pose_metrics.cpp
  reference_2d.cpp
  report.cpp
  self_consistency.cpp
  sequence_evaluation.cpp
)
