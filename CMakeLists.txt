cmake_minimum_required(VERSION 3.16)
project(cubemap_slam VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Monocular SLAM for fisheye cameras through a cubemap")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CUBEMAP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CUBEMAP_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
option(CUBEMAP_BUILD_APPS "Build the cubemap_slam command-line tool" ON)
option(CUBEMAP_USE_CCACHE "Compile through ccache when it is installed" ON)
option(CUBEMAP_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
option(CUBEMAP_BUILD_PYTHON "Build the Python module (pybind11, numpy) and its pytest tests" OFF)
# Unity build: each target's sources compiled in batches of 8, so that the Eigen, OpenCV and
# Ceres headers are parsed once per batch: half the compile time of the libraries and the tool
# (476 s against 1030 s of GCC -O2 on a 2-core Xeon). Names in a source's anonymous namespace
# must therefore be unique across its target.
option(CUBEMAP_UNITY_BUILD "Compile each target's sources in batches (unity build)" ON)
set(CMAKE_UNITY_BUILD ${CUBEMAP_UNITY_BUILD})
set(CUBEMAP_SANITIZE "" CACHE STRING "Build with these sanitizers, e.g. address,undefined (tests only)")

if(CUBEMAP_USE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(CCACHE_PROGRAM ccache)
  if(CCACHE_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  endif()
endif()

if(CUBEMAP_SANITIZE)
  # Under ASan, Eigen stops trusting glibc's 16-byte malloc alignment and switches to its own
  # aligned allocator, which must not free memory that OpenGV or Ceres (built without
  # sanitizers) allocated: keep Eigen on malloc, which ASan aligns to 16 bytes too.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  # -fno-sanitize-recover: a finding of UBSan stops the test, and so fails it.
  add_compile_options(-fsanitize=${CUBEMAP_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${CUBEMAP_SANITIZE})
endif()

if(CUBEMAP_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CUBEMAP_BUILD_FUZZERS needs clang (CXX=clang++): libFuzzer is clang's")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link
    -fsanitize-coverage-ignorelist=${PROJECT_SOURCE_DIR}/fuzz/coverage_ignorelist.txt)
endif()

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(CubemapWarnings)
include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)

add_subdirectory(libcubemap)
add_subdirectory(libcubemap_slam)

if(CUBEMAP_BUILD_APPS)
  add_subdirectory(apps)
endif()

if(CUBEMAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(CUBEMAP_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(CUBEMAP_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

if(CUBEMAP_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# Package export: find_package(cubemap CONFIG) gives cubemap::cubemap and cubemap::slam.
include(CMakePackageConfigHelpers)
set(CUBEMAP_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/cubemap")
set(CUBEMAP_VOCABULARY_INSTALL "${CMAKE_INSTALL_DATADIR}/cubemap_slam/orb_k10_l4.cmvoc")
install(EXPORT cubemapTargets
        NAMESPACE cubemap::
        DESTINATION "${CUBEMAP_CMAKE_DIR}")
configure_package_config_file(
  "${PROJECT_SOURCE_DIR}/cmake/cubemapConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/cubemapConfig.cmake"
  INSTALL_DESTINATION "${CUBEMAP_CMAKE_DIR}"
  PATH_VARS CUBEMAP_VOCABULARY_INSTALL)
write_basic_package_version_file(
  "${PROJECT_BINARY_DIR}/cubemapConfigVersion.cmake"
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/cubemapConfig.cmake"
              "${PROJECT_BINARY_DIR}/cubemapConfigVersion.cmake"
        DESTINATION "${CUBEMAP_CMAKE_DIR}")
