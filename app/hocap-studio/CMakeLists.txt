# hocap-studio: the review window. The window's wiring is a library so the GUI tests drive the
# same MainWindow the executable shows.
add_library(hocap_studio_window STATIC
  annotation_controller.cpp
  dataset_scan_dialog.cpp
  findings_dock.cpp
  demo_sequence.cpp
  import_bag_dialog.cpp
  main_window.cpp
  labelling_window.cpp
  main_window_annotate.cpp
  main_window_validation.cpp
  main_window_qa.cpp
  keypoint_picking.cpp
  run_recorder.cpp
  quality_report_dock.cpp
  label_sets.cpp
  playback_clock.cpp
  playback_benchmark.cpp
  run_on_open.cpp
  scene_feeder.cpp
  shortcuts.cpp
  window_capture.cpp
)
target_include_directories(hocap_studio_window PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hocap_studio_window PUBLIC hocap_views hocap_core Qt6::Widgets Qt6::Concurrent PRIVATE hocap_warnings)
set_target_properties(hocap_studio_window PROPERTIES AUTOMOC ON)

add_executable(hocap-studio main.cpp)
target_link_libraries(hocap-studio PRIVATE hocap_studio_window hocap_warnings)
install(TARGETS hocap-studio RUNTIME DESTINATION bin)
