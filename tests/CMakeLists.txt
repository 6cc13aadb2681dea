find_package(GTest REQUIRED)
find_package(Ceres REQUIRED)
find_package(Threads REQUIRED)
include(GoogleTest)

# Where the shared reference data lives; tests skip when it is absent.
set(CUBEMAP_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder of the shared reference data (calibrations, oracle values, real images)")

add_library(cubemap_test_support STATIC
  test_support/board_pose.cc
  test_support/oracle.cc
  test_support/two_view_scene.cc
  test_support/shared_data.cc)
target_include_directories(cubemap_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(cubemap_test_support PRIVATE
  CUBEMAP_DEFAULT_SHARED_DATA="${CUBEMAP_SHARED_DATA_DIR}")
target_link_libraries(cubemap_test_support PUBLIC cubemap::cubemap GTest::gtest Ceres::ceres)

# cubemap_add_test(module/name [ONE_PROCESS] source...): one test binary per source file, each
# of its tests a ctest test; ONE_PROCESS: the whole binary is one ctest test (named module/name),
# for tests that share what is costly to build (a rendered sequence, a map), made once per
# process.
function(cubemap_add_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "ONE_PROCESS" "" "")
  string(REPLACE "/" "_" target "test_${name}")
  add_executable(${target} ${arg_UNPARSED_ARGUMENTS})
  target_link_libraries(${target} PRIVATE cubemap_test_support GTest::gtest_main)
  cubemap_enable_warnings(${target})
  if(arg_ONE_PROCESS)
    add_test(NAME ${name} COMMAND ${target})
    set_tests_properties(${name} PROPERTIES COST 100)  # started before the single tests
  else()
    gtest_discover_tests(${target} TEST_PREFIX "${name}/" DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

# Every test of a sanitized build carries its sanitizers as a label (ctest -L sanitize:...).
if(CUBEMAP_SANITIZE)
  set_property(DIRECTORY PROPERTY LABELS "sanitize:${CUBEMAP_SANITIZE}")
endif()

add_subdirectory(libcubemap)
add_subdirectory(libcubemap_slam)
add_subdirectory(install)
if(TARGET cubemap_slam_cli)  # the command-line tool's tests need it built
  add_subdirectory(cli)
endif()
