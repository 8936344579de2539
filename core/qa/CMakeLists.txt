# core/qa: the dataset quality scan (hocap qa): findings without ground truth.
target_sources(hocap_core PRIVATE
  dataset_scan.cpp
  finding.cpp
  penetration_findings.cpp
  pose_jitter.cpp
)
