# core/synth: the synthetic HO-Cap world (rig, objects, hands, sensors, simulated detectors).
target_sources(hocap_core PRIVATE
  mesh_tools.cpp
  object_catalog.cpp
)
target_sources(hocap_core PRIVATE standin_hand.cpp)
target_sources(hocap_core PRIVATE rig.cpp scene_script.cpp)
target_sources(hocap_core PRIVATE sensor_noise.cpp simulated_detectors.cpp)
target_sources(hocap_core PRIVATE synth_world.cpp)
