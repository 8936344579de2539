# core/qa: the dataset quality scan (hocap qa): findings without ground truth.
target_sources(hocap_core PRIVATE
  dataset_scan.cpp
  dataset_spread.cpp
  finding_thumbnail.cpp
  evidence_findings.cpp
  finding.cpp
  hand_shape.cpp
  hand_swap.cpp
  penetration_findings.cpp
  pose_jitter.cpp
  qa_frames.cpp
  qa_report.cpp
  scan_cache.cpp
  stretches.cpp
  view_evidence.cpp
)
