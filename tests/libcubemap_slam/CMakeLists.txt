function(cubemap_slam_add_test name)
  cubemap_add_test(${name} ${ARGN})
  string(REPLACE "/" "_" target "test_${name}")
  target_link_libraries(${target} PRIVATE cubemap::slam)
endfunction()

cubemap_slam_add_test(libcubemap_slam/trajectory_evaluation trajectory_evaluation_test.cc)
cubemap_slam_add_test(libcubemap_slam/dataset dataset_test.cc)
cubemap_slam_add_test(libcubemap_slam/fisheye_renderer fisheye_renderer_test.cc)
cubemap_slam_add_test(libcubemap_slam/face_cost_functions face_cost_functions_test.cc)
cubemap_slam_add_test(libcubemap_slam/optimization optimization_test.cc)
cubemap_slam_add_test(libcubemap_slam/orb_extractor orb_extractor_test.cc)
cubemap_slam_add_test(libcubemap_slam/orb_features orb_features_test.cc)
cubemap_slam_add_test(libcubemap_slam/ordered_prefetcher ordered_prefetcher_test.cc)
cubemap_slam_add_test(libcubemap_slam/two_view_initializer two_view_initializer_test.cc)
cubemap_slam_add_test(libcubemap_slam/map map_test.cc)
cubemap_slam_add_test(libcubemap_slam/map_update_gate map_update_gate_test.cc)
cubemap_slam_add_test(libcubemap_slam/settings settings_test.cc)

# The data model and features under AddressSanitizer (with LeakSanitizer) and UBSan: their
# sources are compiled again, sanitized, into this test binary; libcubemap links as built.
# (A whole sanitized build: -DCUBEMAP_SANITIZE=address,undefined.)
set(slam_src ${PROJECT_SOURCE_DIR}/libcubemap_slam/src)
add_executable(test_libcubemap_slam_map_asan map_test.cc
  ${slam_src}/map/map.cc ${slam_src}/map/map_update_gate.cc ${slam_src}/rig.cc
  ${slam_src}/features/face_pyramid.cc ${slam_src}/features/orb_descriptor.cc
  ${slam_src}/features/orb_extractor.cc ${slam_src}/features/orb_pattern.cc
  ${slam_src}/features/quadtree_spread.cc)
target_include_directories(test_libcubemap_slam_map_asan PRIVATE ${PROJECT_SOURCE_DIR}/libcubemap_slam/include)
target_link_libraries(test_libcubemap_slam_map_asan PRIVATE cubemap::cubemap opencv_features2d opencv_imgproc
                                                            GTest::gtest_main Threads::Threads)
target_compile_definitions(test_libcubemap_slam_map_asan PRIVATE EIGEN_MALLOC_ALREADY_ALIGNED=1)
target_compile_options(test_libcubemap_slam_map_asan PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                             -fno-sanitize-recover=undefined)
target_link_options(test_libcubemap_slam_map_asan PRIVATE -fsanitize=address,undefined)
gtest_discover_tests(test_libcubemap_slam_map_asan TEST_PREFIX "asan/libcubemap_slam/map/"
                     DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1")
cubemap_slam_add_test(libcubemap_slam/tracking_units tracking_units_test.cc)
cubemap_slam_add_test(libcubemap_slam/local_mapping local_mapping_test.cc)

# End to end on rendered sequences (about a minute); label end_to_end, which the
# ThreadSanitizer build runs (scripts/tsan.sh).
add_executable(test_libcubemap_slam_slam_system slam_system_test.cc)
target_link_libraries(test_libcubemap_slam_slam_system PRIVATE cubemap::slam GTest::gtest_main)
cubemap_enable_warnings(test_libcubemap_slam_slam_system)
gtest_discover_tests(test_libcubemap_slam_slam_system TEST_PREFIX "end_to_end/"
                     DISCOVERY_TIMEOUT 60 PROPERTIES LABELS end_to_end TIMEOUT 900)

cubemap_slam_add_test(libcubemap_slam/place_recognition place_recognition_test.cc)
target_compile_definitions(test_libcubemap_slam_place_recognition PRIVATE
  CUBEMAP_DEFAULT_VOCABULARY="${PROJECT_SOURCE_DIR}/data/vocabulary/orb_k10_l4.cmvoc")

# Relocalization end to end (rendered room walks with a gap, a covered lens, another scene).
add_executable(test_libcubemap_slam_relocalization relocalization_test.cc)
target_link_libraries(test_libcubemap_slam_relocalization PRIVATE cubemap::slam GTest::gtest_main)
target_compile_definitions(test_libcubemap_slam_relocalization PRIVATE
  CUBEMAP_DEFAULT_VOCABULARY="${PROJECT_SOURCE_DIR}/data/vocabulary/orb_k10_l4.cmvoc")
cubemap_enable_warnings(test_libcubemap_slam_relocalization)
gtest_discover_tests(test_libcubemap_slam_relocalization TEST_PREFIX "end_to_end/"
                     DISCOVERY_TIMEOUT 60 PROPERTIES LABELS end_to_end TIMEOUT 900)

cubemap_slam_add_test(libcubemap_slam/loop_closing loop_closing_test.cc)

# Loop closing end to end (a rendered block loop and a straight street, about 3 minutes).
add_executable(test_libcubemap_slam_loop_closing_end_to_end loop_closing_end_to_end_test.cc)
target_link_libraries(test_libcubemap_slam_loop_closing_end_to_end PRIVATE cubemap::slam GTest::gtest_main)
target_compile_definitions(test_libcubemap_slam_loop_closing_end_to_end PRIVATE
  CUBEMAP_DEFAULT_VOCABULARY="${PROJECT_SOURCE_DIR}/data/vocabulary/orb_k10_l4.cmvoc")
cubemap_enable_warnings(test_libcubemap_slam_loop_closing_end_to_end)
gtest_discover_tests(test_libcubemap_slam_loop_closing_end_to_end TEST_PREFIX "end_to_end/"
                     DISCOVERY_TIMEOUT 60 PROPERTIES LABELS end_to_end TIMEOUT 1200)
