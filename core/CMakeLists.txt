# hocap_core: every algorithm and file format. No Qt here: the GUI and the CLI both call it.
file(READ ${HOCAP_RESOURCES_DIR}/hocap-objects.tsv HOCAP_OBJECTS_TSV)
configure_file(io/object_list_data.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/io/object_list_data.h @ONLY)
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/version.h @ONLY)

add_library(hocap_core STATIC
  io/annotation_files.cpp
  io/atomic_write.cpp
  io/calibration.cpp
  io/depth_png.cpp
  io/file_lock.cpp
  io/image_io.cpp
  io/mesh_io.cpp
  io/npy.cpp
  io/npz.cpp
  io/object_list.cpp
  io/pickle_writer.cpp
  io/pose_text.cpp
  io/pose_tracks.cpp
  io/safe_path.cpp
  io/sequence.cpp
  io/sequence_check.cpp
  io/sequence_meta.cpp
  io/tar_gz.cpp
  io/utc_time.cpp
  io/yaml_fields.cpp
  concurrency/parallel_for.cpp
  concurrency/job_queue.cpp
)
target_include_directories(hocap_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(hocap_core
  PUBLIC Eigen3::Eigen opencv_core nlohmann_json::nlohmann_json yaml-cpp Ceres::ceres
  PRIVATE hocap_warnings opencv_imgcodecs opencv_imgproc opencv_surface_matching assimp::assimp PkgConfig::LIBZIP ZLIB::ZLIB PkgConfig::LIBDEFLATE)
set_target_properties(hocap_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Each concern adds its sources to hocap_core from its own folder.
add_subdirectory(geometry)
add_subdirectory(hands)
add_subdirectory(synth)
add_subdirectory(sdf)
add_subdirectory(objects)
add_subdirectory(joint)
add_subdirectory(hololens)
add_subdirectory(pipeline)
add_subdirectory(eval)
add_subdirectory(detect)
add_subdirectory(export)
add_subdirectory(review)
add_subdirectory(capture)
add_subdirectory(qa)
