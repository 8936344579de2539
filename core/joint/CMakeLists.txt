# core/joint: joint hand-object refinement (the paper's last refinement).
target_sources(hocap_core PRIVATE
  joint_refiner.cpp
)
