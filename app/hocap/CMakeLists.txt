# `hocap`: the command line. Wiring only: every command calls hocap_core objects.
add_executable(hocap
  main.cpp
  info_command.cpp
  synth_command.cpp
  run_command.cpp
  run_options.cpp
  fix_command.cpp
  qa_command.cpp
  eval_command.cpp
  bench_command.cpp
  bench_hands_fit.cpp
  bench_hands_triangulate.cpp
  bench_hololens.cpp
  bench_qa.cpp
  bench_joint.cpp
  bench_landmarks.cpp
  bench_segmentation.cpp
  export_command.cpp
)
target_link_libraries(hocap PRIVATE hocap_core hocap_warnings CLI11::CLI11 nlohmann_json::nlohmann_json)
# The hand-triangulation bench's baseline is OpenCV's DLT.
target_link_libraries(hocap PRIVATE opencv_calib3d)
# `hocap hands IMAGE`: MediaPipe Hands on one image (core/detect).
target_sources(hocap PRIVATE hands_command.cpp)
target_link_libraries(hocap PRIVATE opencv_imgcodecs)
install(TARGETS hocap RUNTIME DESTINATION bin)
# `hocap objects list|show|add`: the object registry (core/objects).
target_sources(hocap PRIVATE objects_command.cpp labels_command.cpp submit_command.cpp)
# `hocap import-bag`: a ROS bag of the rig to a recording (core/capture).
target_sources(hocap PRIVATE import_bag_command.cpp bench_import_bag.cpp)
