# core/capture: a ROS 1 bag of the capture rig to a synchronised HO-Cap recording.
# ROS 1's message headers use std::allocator<void>::rebind, which C++20 removed, so the two
# files that include them build as C++17 in their own library; their headers expose no ROS type.
add_library(hocap_rosbag STATIC bag_reader.cpp bag_writer.cpp)
set_target_properties(hocap_rosbag PROPERTIES CXX_STANDARD 17 POSITION_INDEPENDENT_CODE ON)
target_include_directories(hocap_rosbag PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(hocap_rosbag PRIVATE hocap_warnings hocap_rosbag_deps)

target_sources(hocap_core PRIVATE
  bag_import.cpp
  import_resume.cpp
  rig_calibration.cpp
  frame_writer.cpp
  pose_interpolation.cpp
  rig_bag.cpp
  stream_sync.cpp
  topic_map.cpp
)
target_link_libraries(hocap_core PUBLIC hocap_rosbag)
