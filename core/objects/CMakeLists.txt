# core/objects
target_sources(hocap_core PRIVATE pose_fusion.cpp)
target_sources(hocap_core PRIVATE sdf_tracker.cpp sdf_points_cost.cpp track_starts.cpp icp_baseline.cpp global_init.cpp scan_registration.cpp)
# PCL's registration (ICP, the bench baseline) needs its search structures; no VTK or Qt.
target_link_libraries(hocap_core PRIVATE pcl_registration pcl_search pcl_kdtree)
# GCC 12 flags Eigen's SSE loads inside PCL's Umeyama as out of bounds (a known false positive
# of -Warray-bounds with Eigen 3.4); our own code keeps the warning.
set_source_files_properties(icp_baseline.cpp TARGET_DIRECTORY hocap_core PROPERTIES COMPILE_OPTIONS -Wno-array-bounds)
# The object registry: one SQLite file shared by every window and process (WAL).
target_sources(hocap_core PRIVATE object_registry.cpp object_import.cpp object_symmetry.cpp object_attach.cpp registry_sql.cpp)
target_link_libraries(hocap_core PRIVATE SQLite::SQLite3)
