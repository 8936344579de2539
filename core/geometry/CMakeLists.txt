# core/geometry: camera model, SE(3), depth to points, fusion, the CPU rasteriser.
target_sources(hocap_core PRIVATE
  depth_points.cpp
  pinhole_camera.cpp
  rasterizer.cpp
  se3.cpp
  voxel_downsample.cpp
)
# PCL headers only in voxel_downsample.cpp; its libraries need no VTK or Qt (stack-notes.md).
target_include_directories(hocap_core SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(hocap_core PRIVATE pcl_common pcl_filters)
