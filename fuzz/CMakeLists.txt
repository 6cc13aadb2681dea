# libFuzzer targets (clang): cmake -DCUBEMAP_BUILD_FUZZERS=ON with CXX=clang++; everything is
# then built with -fsanitize=fuzzer-no-link (coverage for the fuzzer) and, as every fuzz build
# should be, with CUBEMAP_SANITIZE=address,undefined. scripts/fuzz.sh builds and runs them.
# The targets link only the readers' sources (and what those need), not the whole libraries:
# a fuzz build in CI compiles about twenty files.
set(cubemap_src ${PROJECT_SOURCE_DIR}/libcubemap/src)
set(slam_src ${PROJECT_SOURCE_DIR}/libcubemap_slam/src)
add_library(cubemap_readers STATIC
  ${cubemap_src}/ocam_io.cc ${cubemap_src}/ocam_model.cc ${cubemap_src}/key_value_file.cc
  ${cubemap_src}/similarity3.cc ${cubemap_src}/cube_face.cc ${cubemap_src}/cubemap_remapper.cc
  ${cubemap_src}/pixel_warp.cc ${cubemap_src}/pixel_warp_kernels.cc
  ${cubemap_src}/bearing_correspondence.cc ${cubemap_src}/inlier_metrics.cc
  ${cubemap_src}/triangulation.cc ${cubemap_src}/epipolar.cc
  ${cubemap_src}/camera_models/camera_file.cc ${cubemap_src}/camera_models/camera_rig_file.cc
  ${cubemap_src}/camera_models/camera_model.cc
  ${cubemap_src}/camera_models/kannala_brandt.cc ${cubemap_src}/camera_models/radial_tangential.cc
  ${slam_src}/optim/residual_metric.cc
  ${slam_src}/io/atomic_file.cc ${slam_src}/io/dataset.cc ${slam_src}/io/gray_image.cc
  ${slam_src}/io/image_header.cc
  ${slam_src}/io/text_records.cc ${slam_src}/io/tum_trajectory.cc ${slam_src}/settings.cc
  ${slam_src}/rig.cc ${slam_src}/place/vocabulary.cc ${slam_src}/place/vocabulary_io.cc
  ${slam_src}/features/hamming_distance.cc
  ${slam_src}/io/binary_io.cc ${slam_src}/io/map_file.cc ${slam_src}/map/map.cc
  ${slam_src}/map/map_atlas.cc ${slam_src}/map/map_contents.cc ${slam_src}/map/map_elements.cc
  ${slam_src}/map/map_store.cc ${slam_src}/map/covisibility_graph.cc
  ${slam_src}/map/correction_log.cc ${slam_src}/map/map_update_gate.cc ${slam_src}/features/orb_extractor.cc
  ${slam_src}/features/face_pyramid.cc ${slam_src}/features/orb_descriptor.cc
  ${slam_src}/features/orb_pattern.cc ${slam_src}/features/quadtree_spread.cc
  ${slam_src}/eval/trajectory_evaluation.cc)
target_include_directories(cubemap_readers PUBLIC ${PROJECT_SOURCE_DIR}/libcubemap/include
                                                  ${PROJECT_SOURCE_DIR}/libcubemap_slam/include)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
target_link_libraries(cubemap_readers PUBLIC Eigen3::Eigen opencv_core opencv_imgproc
                                             opencv_imgcodecs opencv_features2d yaml-cpp
                                             nlohmann_json::nlohmann_json)
target_compile_definitions(cubemap_readers PUBLIC CUBEMAP_VERSION_STRING="fuzz")
# Not a unity build: this target takes sources from both libraries, whose anonymous namespaces
# are unique per library only (map_file.cc and vocabulary_io.cc both have a kMagic).
set_target_properties(cubemap_readers PROPERTIES UNITY_BUILD OFF)

set(CUBEMAP_FUZZERS ocam_calib_txt cubemapslam_yaml ocam_model settings image_list tum_trajectory
    vocabulary dbow2_text gray_image camera_file map_file)
foreach(name ${CUBEMAP_FUZZERS})
  add_executable(fuzz_${name} ${name}_fuzzer.cc)
  target_link_libraries(fuzz_${name} PRIVATE cubemap_readers)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
