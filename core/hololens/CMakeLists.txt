# core/hololens: HoloLens PV camera pose refinement against the rendered scene
target_sources(hocap_core PRIVATE
  pv_pose_refiner.cpp
)
