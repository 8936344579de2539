cmake_minimum_required(VERSION 3.25)
# C is needed: Debian's VTK is built with MPI and its config asks for MPI::MPI_C.
project(hocap-studio VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "HO-Cap Studio: multi-view hand-object annotation")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(HOCAP_BUILD_TESTS "Build the Qt Test suites" ON)
option(HOCAP_WERROR "Treat warnings in our code as errors" OFF)

option(HOCAP_FUZZ "Build only the fuzz harnesses with clang, libFuzzer and ASan/UBSan (preset fuzz)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# Links are much of a cold build: about 110 test programs each pull from the static core (900 MB
# with debug info). GNU ld took 11 s for one of them here, lld 2.5 s: lld where it is installed.
option(HOCAP_USE_LLD "Link with lld when the compiler can" ON)
if(HOCAP_USE_LLD)
  include(CheckLinkerFlag)
  check_linker_flag(CXX "-fuse-ld=lld" HOCAP_HAVE_LLD)
  if(HOCAP_HAVE_LLD)
    add_link_options(-fuse-ld=lld)
  endif()
endif()

if(HOCAP_FUZZ)
  include(tests/fuzz/fuzz_build.cmake)
  return()
endif()

# Debug info in .dwo files beside the objects instead of in every program: each of the ~130
# test programs would otherwise carry its own copy of the core's, and on a nearly full disk lld
# dies of SIGBUS writing its memory-mapped output. What split DWARF leaves in a program (line
# tables, and the pubnames GCC adds for gdb's index) is compressed: a GUI test program is 34 MB
# instead of 224 MB uncompressed (its link 0.5 s longer).
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-gsplit-dwarf HOCAP_HAVE_SPLIT_DWARF)
if(HOCAP_HAVE_SPLIT_DWARF)
  add_compile_options($<$<CONFIG:RelWithDebInfo,Debug>:-gsplit-dwarf>)
endif()
include(CheckLinkerFlag)
check_linker_flag(CXX "-Wl,--compress-debug-sections=zlib" HOCAP_HAVE_COMPRESSED_DEBUG)
if(HOCAP_HAVE_COMPRESSED_DEBUG)
  add_link_options($<$<CONFIG:RelWithDebInfo,Debug>:-Wl,--compress-debug-sections=zlib>)
endif()

# --- The find_package block. Order matters (see stack-notes.md):
# PCL's config would find VTK with GUISupportQt and drag Qt5 into the process,
# so PCL is found first with VTK disabled, and only its algorithm libraries are used.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)
find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree search filters sample_consensus
             registration segmentation features)
unset(CMAKE_DISABLE_FIND_PACKAGE_VTK)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel CommonTransforms
             FiltersSources FiltersCore RenderingCore RenderingOpenGL2 RenderingAnnotation
             InteractionStyle RenderingFreeType)
# Without components, OpenCV_LIBS would hold highgui (Qt5) and viz (VTK).
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d video videoio dnn surface_matching)
find_package(Ceres 2.1 REQUIRED)
find_package(assimp REQUIRED)
find_package(glm REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
# Debian's libzip CMake config insists on the zipcmp/zipmerge tools: pkg-config needs none.
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
# Depth PNGs of bag imports (core/io/depth_png.cpp).
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
# The object registry (core/objects/object_registry.cpp) through the sqlite3 C API.
find_package(SQLite3 REQUIRED)
find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets OpenGLWidgets Concurrent Sql Test)
# ROS 1 bags (core/capture) through Debian's librosbag-storage; see core/capture/CMakeLists.txt.
include(cmake/rosbag.cmake)

# Warnings apply to our targets only; third-party headers come in as SYSTEM.
add_library(hocap_warnings INTERFACE)
target_compile_options(hocap_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wconversion -Wno-sign-conversion)
if(HOCAP_WERROR)
  target_compile_options(hocap_warnings INTERFACE -Werror)
endif()

set(HOCAP_RESOURCES_DIR ${CMAKE_CURRENT_SOURCE_DIR}/resources)

add_subdirectory(core)
add_subdirectory(views)
add_subdirectory(app)
include(packaging/cpack.cmake)

if(HOCAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
