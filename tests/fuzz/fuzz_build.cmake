# The `fuzz` preset's build (HOCAP_FUZZ=ON, clang): only the readers the harnesses reach, built
# with ASan/UBSan and libFuzzer's coverage, so a campaign's build takes minutes, not the whole
# project's half hour. Included by the top-level CMakeLists.txt instead of the normal targets.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "HOCAP_FUZZ needs clang (libFuzzer): use `cmake --preset fuzz`")
endif()
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(assimp REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)

set(sanitizers -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
add_compile_options(${sanitizers} -fsanitize=fuzzer-no-link)
add_link_options(${sanitizers})

add_library(hocap_warnings INTERFACE)
target_compile_options(hocap_warnings INTERFACE -Wall -Wextra -Wno-sign-conversion)

file(READ ${CMAKE_SOURCE_DIR}/resources/hocap-objects.tsv HOCAP_OBJECTS_TSV)
set(gen ${CMAKE_BINARY_DIR}/generated)
configure_file(${CMAKE_SOURCE_DIR}/core/io/object_list_data.h.in ${gen}/io/object_list_data.h @ONLY)
configure_file(${CMAKE_SOURCE_DIR}/core/version.h.in ${gen}/version.h @ONLY)

file(GLOB io_sources ${CMAKE_SOURCE_DIR}/core/io/*.cpp)
set(c ${CMAKE_SOURCE_DIR}/core)
add_library(hocap_fuzz_core STATIC ${io_sources}
  ${c}/geometry/se3.cpp ${c}/geometry/pinhole_camera.cpp
  ${c}/hands/mano_model.cpp
  ${c}/pipeline/constraints.cpp ${c}/pipeline/prompt_set.cpp ${c}/pipeline/frame_range.cpp
  ${c}/review/edit_history.cpp
  ${c}/eval/reference_2d.cpp ${c}/eval/annotation_sets.cpp
  ${c}/detect/tflite_model.cpp ${c}/detect/worker_protocol.cpp
  ${c}/capture/frame_writer.cpp)
target_include_directories(hocap_fuzz_core PUBLIC ${c} ${gen})
target_link_libraries(hocap_fuzz_core
  PUBLIC Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json yaml-cpp
         assimp::assimp PkgConfig::LIBZIP ZLIB::ZLIB PkgConfig::LIBDEFLATE
  PRIVATE hocap_warnings)

add_subdirectory(tests/fuzz)
