cmake_minimum_required(VERSION 3.18)
project(kinfilter VERSION 0.1.0 LANGUAGES CXX)

# One static core, linked by the Python module, the C++ tests, the benchmarks and embedders.
# scikit-build-core defines SKBUILD; a plain CMake build makes the C++ package instead.
if(DEFINED SKBUILD)
  set(_kinfilter_python_default ON)
else()
  set(_kinfilter_python_default OFF)
endif()
option(KINFILTER_BUILD_PYTHON "Build the pybind11 module" ${_kinfilter_python_default})
option(KINFILTER_BUILD_TESTS "Build the GoogleTest suite" OFF)
option(KINFILTER_BUILD_BENCHMARKS "Build the Google Benchmark harness" OFF)
option(KINFILTER_SANITIZE "Build everything with AddressSanitizer and UBSan (the C++ tests' CI build)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

if(KINFILTER_SANITIZE)
  # Every target, the test drivers OpenNI2 loads included; UBSan stops at its first report so
  # that a test with one fails.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
# OpenNI2 is needed at build time for its headers only: openni2_api.cpp loads the library at
# run time (see the comment at its top), so neither the core nor its consumers link it.
find_path(KINFILTER_OPENNI2_INCLUDE_DIR OniCAPI.h PATH_SUFFIXES openni2)
if(KINFILTER_OPENNI2_INCLUDE_DIR)
  set(KINFILTER_HAVE_OPENNI2 1)
  message(STATUS "kinfilter: capture over OpenNI2 (headers in ${KINFILTER_OPENNI2_INCLUDE_DIR})")
else()
  set(KINFILTER_HAVE_OPENNI2 0)
  message(STATUS "kinfilter: OpenNI2 headers not found; capture will report that it is unavailable")
endif()
# Debian's libfcl-dev (0.7) exports the target `fcl` (no namespace), which links libccd.
find_package(fcl CONFIG REQUIRED)
# toml++ (Debian's libtomlplusplus-dev) reads the performer file. Its headers only: Debian's
# CMake target links a shared build of it, which embedders and the wheel would then need too.
find_path(KINFILTER_TOMLPLUSPLUS_INCLUDE_DIR toml++/toml.h REQUIRED)

add_library(kinfilter_core STATIC
  cpp/src/skeleton.cpp
  cpp/src/body_model.cpp
  cpp/src/height_estimate.cpp
  cpp/src/limb_ik.cpp
  cpp/src/spline.cpp
  cpp/src/pose_filter.cpp
  cpp/src/pipeline.cpp
  cpp/src/stages_observe.cpp
  cpp/src/stages_gate.cpp
  cpp/src/frame_checks.cpp
  cpp/src/place_limbs.cpp
  cpp/src/pose_output.cpp
  cpp/src/observation_trust.cpp
  cpp/src/body_flip.cpp
  cpp/src/depth_check.cpp
  cpp/src/stand_in.cpp
  cpp/src/smoother.cpp
  cpp/src/multi_filter.cpp
  cpp/src/peers.cpp
  cpp/src/frame_timing.cpp
  cpp/src/capture.cpp
  cpp/src/capture_session.cpp
  cpp/src/capture_skeletons.cpp
  cpp/src/keraal.cpp
  cpp/src/collision.cpp
  cpp/src/collision_sizing.cpp
  cpp/src/collision_pairs.cpp
  cpp/src/collision_placement.cpp
  cpp/src/collision_scene.cpp
  cpp/src/collision_push_out.cpp
  cpp/src/performer.cpp
)
add_library(kinfilter::kinfilter ALIAS kinfilter_core)
set_target_properties(kinfilter_core PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  EXPORT_NAME kinfilter
  OUTPUT_NAME kinfilter)
target_include_directories(kinfilter_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(kinfilter_core PUBLIC Eigen3::Eigen Threads::Threads ${CMAKE_DL_LIBS} PRIVATE fcl)
set_source_files_properties(cpp/src/capture_skeletons.cpp PROPERTIES
  COMPILE_DEFINITIONS KINFILTER_HAVE_OPENNI2=${KINFILTER_HAVE_OPENNI2})
# The session's device over OpenNI2, or, without its headers, the one place that says so.
if(KINFILTER_HAVE_OPENNI2)
  target_sources(kinfilter_core PRIVATE
    cpp/src/openni2_api.cpp
    cpp/src/openni2_sensor.cpp
    cpp/src/openni2_recorder.cpp)
  # Private: OpenNI2 types stay out of the public headers.
  target_include_directories(kinfilter_core PRIVATE ${KINFILTER_OPENNI2_INCLUDE_DIR})
else()
  target_sources(kinfilter_core PRIVATE cpp/src/capture_without_openni2.cpp)
endif()
# performer.cpp alone includes toml++, compiled into it (TOML_HEADER_ONLY): the exported target
# and the public headers know nothing of it.
set_source_files_properties(cpp/src/performer.cpp PROPERTIES COMPILE_DEFINITIONS TOML_HEADER_ONLY=1)
# Naming the compiler's own /usr/include again would break its #include_next chain.
if(NOT KINFILTER_TOMLPLUSPLUS_INCLUDE_DIR IN_LIST CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES)
  set_property(SOURCE cpp/src/performer.cpp APPEND PROPERTY
    INCLUDE_DIRECTORIES ${KINFILTER_TOMLPLUSPLUS_INCLUDE_DIR})
endif()
target_compile_options(kinfilter_core PRIVATE -Wall -Wextra -Wpedantic)

if(KINFILTER_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(_core MODULE
    bindings/module.cpp
    bindings/bind_skeleton.cpp
    bindings/bind_depth.cpp
    bindings/bind_filter.cpp
    bindings/bind_capture.cpp
    bindings/bind_collision.cpp
    bindings/bind_multi.cpp
    bindings/bind_peers.cpp
    bindings/bind_performer.cpp)
  target_link_libraries(_core PRIVATE kinfilter_core)
  install(TARGETS _core LIBRARY DESTINATION kinfilter)
else()
  # The C++ package: find_package(kinfilter) then link kinfilter::kinfilter; no Python involved.
  install(TARGETS kinfilter_core EXPORT kinfilterTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY cpp/include/kinfilter DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT kinfilterTargets NAMESPACE kinfilter::
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/kinfilter)
  configure_package_config_file(cmake/kinfilterConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/kinfilterConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/kinfilter)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/kinfilterConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/kinfilterConfig.cmake
    ${CMAKE_CURRENT_BINARY_DIR}/kinfilterConfigVersion.cmake
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/kinfilter)
endif()

if(KINFILTER_BUILD_TESTS OR KINFILTER_BUILD_BENCHMARKS)
  # The recordings others made, which the project never copies in: a folder laid out as
  # kinfilter.datasets names them (the Makefile passes ../shared/data, or the folder
  # `kinfilter data --fetch --into` filled).
  set(KINFILTER_DATA "$ENV{KINFILTER_DATA}" CACHE PATH "Folder of the recordings the tests and benchmarks read")
  if(NOT EXISTS "${KINFILTER_DATA}/keraal/G3-Kinect-CTK-P1T1-Unknown-C-0.txt")
    message(FATAL_ERROR "KINFILTER_DATA: expected the recordings' folder (keraal/, azure_kinect/, cmu_mocap/), "
                        "got '${KINFILTER_DATA}'; `kinfilter data --fetch --into FOLDER` fills one")
  endif()
endif()
if(KINFILTER_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
  add_subdirectory(tests/fuzz)
  if(KINFILTER_HAVE_OPENNI2)
    add_subdirectory(tests/drivers)
  endif()
endif()
if(KINFILTER_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks/cpp)
endif()
