cmake_minimum_required(VERSION 3.22)
project(robohop VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Static module libraries are linked into shared plugins (and the Python
# module): position-independent code everywhere.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
include(GNUInstallDirs)
# Plugins (librobohop_torch.so, librobohop_opencv_io.so) in the build tree,
# where core/plugin.cc finds them (and in lib/robohop when installed).
set(ROBOHOP_PLUGIN_OUTPUT_DIR ${PROJECT_BINARY_DIR}/lib/robohop)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(ROBOHOP_BUILD_TESTS "Build the GoogleTest suites" ON)
option(ROBOHOP_BUILD_BENCH "Build the Google Benchmark suites" ON)
option(ROBOHOP_BUILD_PYTHON "Build the Python package when Python and pybind11 are found" ON)
# Memory and undefined-behaviour checks for the whole build (scripts/sanitize.sh).
option(ROBOHOP_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
# libFuzzer targets in fuzz/ (clang only; scripts/sanitize.sh builds them).
option(ROBOHOP_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

# The library links core, imgproc, features2d and calib3d (keypoints) only;
# imgcodecs and videoio are linked by
# the OpenCV I/O plugin and tests, ximgproc by one test (docs/MODULES.md).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc features2d calib3d imgcodecs videoio ximgproc)
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(TIFF REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(WEBP REQUIRED IMPORTED_TARGET libwebp)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)

# Neural models (SAM, FastSAM, DINOv2, CLIP) through libtorch TorchScript.
# AUTO: on when Torch is found (Debian's libtorch-dev, or a user's own
# libtorch through CMAKE_PREFIX_PATH); ON: required; OFF: model commands say
# how to enable them.
set(ROBOHOP_WITH_TORCH AUTO CACHE STRING "libtorch model backend: AUTO, ON or OFF")
set_property(CACHE ROBOHOP_WITH_TORCH PROPERTY STRINGS AUTO ON OFF)
set(ROBOHOP_TORCH_ENABLED OFF)
if(NOT ROBOHOP_WITH_TORCH STREQUAL "OFF")
  if(ROBOHOP_WITH_TORCH STREQUAL "ON")
    find_package(Torch REQUIRED)
  else()
    find_package(Torch QUIET)
  endif()
  if(Torch_FOUND OR TORCH_FOUND)
    set(ROBOHOP_TORCH_ENABLED ON)
  endif()
endif()
message(STATUS "robohop: libtorch model backend ${ROBOHOP_TORCH_ENABLED}")

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

if(ROBOHOP_SANITIZE)
  # Errors stop the program (no recovery), so a test that triggers UB fails.
  set(ROBOHOP_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all
      -fno-omit-frame-pointer)
  add_compile_options(${ROBOHOP_SANITIZER_FLAGS})
  add_link_options(${ROBOHOP_SANITIZER_FLAGS})
  message(STATUS "robohop: ASan + UBSan ON")
endif()
if(ROBOHOP_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ROBOHOP_BUILD_FUZZERS needs clang (libFuzzer): "
                        "CXX=clang++-14 cmake -DROBOHOP_BUILD_FUZZERS=ON ...")
  endif()
  # Coverage feedback from the library code the fuzzers drive.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

include(cmake/RobohopModule.cmake)
include(cmake/Httplib.cmake)

if(ROBOHOP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

add_subdirectory(src/robohop)
# The Python package (when python3-dev and pybind11 are found).
if(ROBOHOP_BUILD_PYTHON)
  add_subdirectory(python)
endif()
# ROS 1 nodes, the bag plugin and their tests (when Debian's ROS 1 is found;
# ROBOHOP_WITH_ROS=AUTO|ON|OFF, see ros/CMakeLists.txt).
add_subdirectory(ros)
if(ROBOHOP_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

if(ROBOHOP_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()

# The install routes the README documents, each run end to end:
# `cmake --install` to a temporary prefix (the installed binary, its plugins
# found from that prefix, the Python package), and `pip install .` into a
# temporary venv, offline, reusing this build (skipped, exit 77, only when
# python3-venv is absent).
if(ROBOHOP_BUILD_TESTS)
  add_test(NAME install_prefix_runs
           COMMAND sh ${PROJECT_SOURCE_DIR}/cmake/install_test.sh ${PROJECT_BINARY_DIR})
  if(TARGET _robohop AND EXISTS /usr/bin/python3)
    add_test(NAME pip_install_venv
             COMMAND sh ${PROJECT_SOURCE_DIR}/cmake/pip_install_test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
    set_tests_properties(pip_install_venv PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
  endif()
  set_tests_properties(install_prefix_runs PROPERTIES TIMEOUT 600)
  # The Slurm and Kubernetes setups of a sharded build (deploy/README.md).
  add_subdirectory(deploy)
endif()
