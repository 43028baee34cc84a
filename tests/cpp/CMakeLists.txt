find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(kinfilter_tests
  test_limb_ik.cpp
  test_pose_filter.cpp
  test_spline.cpp
  test_stages.cpp
  test_depth_check.cpp
  test_collision.cpp
  test_keraal.cpp
  test_skeleton.cpp
  test_height_estimate.cpp
  test_multi_filter.cpp
  test_body_flip.cpp

  test_peers.cpp
  test_performer.cpp)
target_link_libraries(kinfilter_tests PRIVATE kinfilter_core GTest::gtest_main)
# The recordings others made are read where they are kept (KINFILTER_DATA, the top-level
# CMakeLists.txt), the project's own test files from tests/data and the package.
set(_test_files
  KINFILTER_TEST_RECORDINGS="${KINFILTER_DATA}"
  KINFILTER_TEST_FILES="${PROJECT_SOURCE_DIR}/tests/data"
  KINFILTER_STANDING_POSE="${PROJECT_SOURCE_DIR}/python/kinfilter/evaluation/standing_kinect_v2.csv")
target_compile_definitions(kinfilter_tests PRIVATE ${_test_files})
gtest_discover_tests(kinfilter_tests DISCOVERY_MODE PRE_TEST)

if(KINFILTER_HAVE_OPENNI2)
  # The OpenNI2 sandbox the test drivers' folder assembles (tests/drivers/openni2_sandbox.cmake).
  set(_sandbox ${PROJECT_BINARY_DIR}/tests/drivers/openni2)
  add_executable(kinfilter_capture_tests test_capture.cpp)
  target_link_libraries(kinfilter_capture_tests PRIVATE kinfilter_core GTest::gtest_main)
  target_compile_definitions(kinfilter_capture_tests PRIVATE
    KINFILTER_TEST_OPENNI2="${_sandbox}/libOpenNI2.so.0"
    KINFILTER_TEST_NITE="${PROJECT_BINARY_DIR}/tests/drivers/nite/libNiTE2.so"
    ${_test_files})
  add_dependencies(kinfilter_capture_tests KinfilterTestDevice NiTE2)
  # One process per test: OpenNI2 is chosen once per process. Alone, not beside the other
  # tests: they record from a 30 fps driver in real time, and a reader short of CPU lags the
  # recorder, which then holds frames past the frame limit (7 asked, 8 recorded).
  gtest_discover_tests(kinfilter_capture_tests DISCOVERY_MODE PRE_TEST PROPERTIES RUN_SERIAL TRUE)
endif()

# The embedding example is built against the installed package, as firmware would use it; the
# sanitizer build installs nothing, and the example's code is the core's, tested above.
if(KINFILTER_SANITIZE)
  return()
endif()
add_test(NAME embed_example_configure
  COMMAND ${CMAKE_COMMAND} -S ${PROJECT_SOURCE_DIR}/examples/cpp/embed
          -B ${CMAKE_CURRENT_BINARY_DIR}/embed -G ${CMAKE_GENERATOR}
          -DCMAKE_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
          -DCMAKE_PREFIX_PATH=${CMAKE_INSTALL_PREFIX})
add_test(NAME embed_example_build
  COMMAND ${CMAKE_COMMAND} --build ${CMAKE_CURRENT_BINARY_DIR}/embed)
add_test(NAME embed_example_run COMMAND ${CMAKE_CURRENT_BINARY_DIR}/embed/embed_filter)
set_tests_properties(embed_example_configure PROPERTIES FIXTURES_SETUP embed_configured)
set_tests_properties(embed_example_build PROPERTIES
  FIXTURES_REQUIRED embed_configured FIXTURES_SETUP embed_built)
set_tests_properties(embed_example_run PROPERTIES
  FIXTURES_REQUIRED embed_built PASS_REGULAR_EXPRESSION "bone lengths exact")
# A performer file (the hand-written one of the performer tests), run in C++ on a KERAAL trial.
add_test(NAME embed_performer_run
  COMMAND ${CMAKE_CURRENT_BINARY_DIR}/embed/embed_performer
          ${PROJECT_SOURCE_DIR}/tests/data/performer/performer.toml
          ${KINFILTER_DATA}/keraal/G3-Kinect-CTK-P1T1-Unknown-C-0.txt)
set_tests_properties(embed_performer_run PROPERTIES
  FIXTURES_REQUIRED embed_built PASS_REGULAR_EXPRESSION "learned bone lengths kept")
add_test(NAME embed_multi_bodies_run COMMAND ${CMAKE_CURRENT_BINARY_DIR}/embed/embed_multi_bodies)
set_tests_properties(embed_multi_bodies_run PROPERTIES
  FIXTURES_REQUIRED embed_built PASS_REGULAR_EXPRESSION "retired the body that left")
if(KINFILTER_HAVE_OPENNI2)
  # The real path: the installed package loads OpenNI2 and lists the test driver's device.
  add_test(NAME embed_capture_run
    COMMAND ${CMAKE_CURRENT_BINARY_DIR}/embed/embed_capture --openni2 ${_sandbox}/libOpenNI2.so.0)
  set_tests_properties(embed_capture_run PROPERTIES FIXTURES_REQUIRED embed_built
    PASS_REGULAR_EXPRESSION "capture: OpenNI2 [^\n]*, 1 device\\(s\\)\n  kinfilter-test://camera \\(kinfilter test device\\)")
else()
  # Built without the OpenNI2 headers, capture says so.
  add_test(NAME embed_capture_run COMMAND ${CMAKE_CURRENT_BINARY_DIR}/embed/embed_capture)
  set_tests_properties(embed_capture_run PROPERTIES FIXTURES_REQUIRED embed_built
    PASS_REGULAR_EXPRESSION "capture: unavailable: kinfilter was built without OpenNI2")
endif()
