# Debian 12 ships ROS 1's rosbag storage library without a usable pkg-config file (its .pc
# requires a pluginlib.pc that ROS 2's pluginlib does not install), so the pieces are found
# by hand. Its headers pull in ROS 2's pluginlib/class_loader/rcpputils headers, which live
# one folder deeper than the ROS 1 layout expects.
find_path(ROSBAG_INCLUDE_DIR rosbag/bag.h REQUIRED)
find_path(SENSOR_MSGS_INCLUDE_DIR sensor_msgs/Image.h REQUIRED)
find_path(GEOMETRY_MSGS_INCLUDE_DIR geometry_msgs/PoseStamped.h REQUIRED)
find_path(PLUGINLIB_INCLUDE_DIR pluginlib/class_loader.hpp PATH_SUFFIXES pluginlib REQUIRED)
find_path(CLASS_LOADER_INCLUDE_DIR class_loader/multi_library_class_loader.hpp PATH_SUFFIXES class_loader REQUIRED)
find_path(RCPPUTILS_INCLUDE_DIR rcpputils/shared_library.hpp PATH_SUFFIXES rcpputils REQUIRED)
find_path(RCUTILS_INCLUDE_DIR rcutils/types.h PATH_SUFFIXES rcutils REQUIRED)
find_path(AMENT_INDEX_INCLUDE_DIR ament_index_cpp/get_package_prefix.hpp PATH_SUFFIXES ament_index_cpp REQUIRED)
foreach(lib rosbag_storage roscpp_serialization rostime cpp_common console_bridge boost_filesystem)
  find_library(ROSBAG_LIB_${lib} ${lib} REQUIRED)
  list(APPEND ROSBAG_LIBRARIES ${ROSBAG_LIB_${lib}})
endforeach()
add_library(hocap_rosbag_deps INTERFACE)
target_include_directories(hocap_rosbag_deps SYSTEM INTERFACE
  ${ROSBAG_INCLUDE_DIR} ${SENSOR_MSGS_INCLUDE_DIR} ${GEOMETRY_MSGS_INCLUDE_DIR} ${PLUGINLIB_INCLUDE_DIR}
  ${CLASS_LOADER_INCLUDE_DIR} ${RCPPUTILS_INCLUDE_DIR} ${RCUTILS_INCLUDE_DIR} ${AMENT_INDEX_INCLUDE_DIR})
target_link_libraries(hocap_rosbag_deps INTERFACE ${ROSBAG_LIBRARIES})
