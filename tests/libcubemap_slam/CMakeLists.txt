function(cubemap_slam_add_test name)
  cubemap_add_test(${name} ${ARGN})
  string(REPLACE "/" "_" target "test_${name}")
  target_link_libraries(${target} PRIVATE cubemap::slam)
endfunction()

# cubemap_slam_add_end_to_end(name source timeout_s [GROUPS filter...]): a test binary run on
# rendered sequences, label end_to_end (the ThreadSanitizer build runs its threaded tests:
# scripts/tsan.sh), with the default vocabulary; it includes only test_support's headers.
# Each of its tests is a ctest test, except those of a GROUPS filter (a gtest filter such as
# Relocalization.*, or A.x:A.y): one ctest test each, end_to_end/<filter>, one process, for
# tests that share what is costly to make (a rendered sequence, a baseline run).
function(cubemap_slam_add_end_to_end name source timeout)
  cmake_parse_arguments(PARSE_ARGV 3 arg "" "" "GROUPS")
  set(target test_libcubemap_slam_${name})
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE cubemap::slam GTest::gtest_main)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${target} PRIVATE
    CUBEMAP_DEFAULT_VOCABULARY="${PROJECT_SOURCE_DIR}/data/vocabulary/orb_k10_l4.cmvoc")
  cubemap_enable_warnings(${target})
  # COST: ctest -j starts the costliest tests first (a clean build has no timings yet), so that
  # a long test does not start last and run alone.
  foreach(filter ${arg_GROUPS})
    add_test(NAME end_to_end/${filter} COMMAND ${target} --gtest_filter=${filter})
    set_tests_properties(end_to_end/${filter} PROPERTIES LABELS end_to_end TIMEOUT ${timeout}
                         COST ${timeout})
  endforeach()
  set(discover_filter "*")
  if(arg_GROUPS)
    list(JOIN arg_GROUPS ":" grouped)
    set(discover_filter "-${grouped}")
  endif()
  gtest_discover_tests(${target} TEST_PREFIX "end_to_end/" DISCOVERY_TIMEOUT 60
                       TEST_FILTER "${discover_filter}"
                       PROPERTIES LABELS end_to_end TIMEOUT ${timeout} COST ${timeout})
endfunction()

# Hand-built views (world points with random descriptors, their exact projections) and the
# circle walk's map built from them, for the units' tests.
add_library(cubemap_slam_test_views STATIC support/synthetic_views.cc support/circle_walk.cc)
target_include_directories(cubemap_slam_test_views PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cubemap_slam_test_views PUBLIC cubemap::slam)
target_compile_definitions(cubemap_slam_test_views PRIVATE
  CUBEMAP_DEFAULT_VOCABULARY="${PROJECT_SOURCE_DIR}/data/vocabulary/orb_k10_l4.cmvoc")
cubemap_enable_warnings(cubemap_slam_test_views)

cubemap_slam_add_test(libcubemap_slam/trajectory_evaluation trajectory_evaluation_test.cc)
cubemap_slam_add_test(libcubemap_slam/dataset dataset_test.cc)
cubemap_slam_add_test(libcubemap_slam/rig_dataset rig_dataset_test.cc)
cubemap_slam_add_test(libcubemap_slam/fisheye_renderer fisheye_renderer_test.cc)
cubemap_slam_add_test(libcubemap_slam/random_sequence random_sequence_test.cc)
cubemap_slam_add_test(libcubemap_slam/face_cost_functions face_cost_functions_test.cc)
cubemap_slam_add_test(libcubemap_slam/optimization optimization_test.cc)
cubemap_slam_add_test(libcubemap_slam/attached_camera attached_camera_test.cc)
cubemap_slam_add_test(libcubemap_slam/orb_extractor orb_extractor_test.cc)
cubemap_slam_add_test(libcubemap_slam/orb_features orb_features_test.cc)
cubemap_slam_add_test(libcubemap_slam/stereo_matching stereo_matching_test.cc)
cubemap_slam_add_test(libcubemap_slam/rig_initializer rig_initializer_test.cc)
cubemap_slam_add_test(libcubemap_slam/ordered_prefetcher ordered_prefetcher_test.cc)
cubemap_slam_add_test(libcubemap_slam/two_view_initializer two_view_initializer_test.cc)
cubemap_slam_add_test(libcubemap_slam/map map_test.cc)
cubemap_slam_add_test(libcubemap_slam/map_update_gate map_update_gate_test.cc)
cubemap_slam_add_test(libcubemap_slam/settings settings_test.cc)

cubemap_slam_add_test(libcubemap_slam/tracking_units tracking_units_test.cc)
cubemap_slam_add_test(libcubemap_slam/tracking_state_units tracking_state_units_test.cc)
cubemap_slam_add_test(libcubemap_slam/local_mapping local_mapping_test.cc)
target_link_libraries(test_libcubemap_slam_local_mapping PRIVATE cubemap_slam_test_views)

# End to end on rendered sequences (about a minute).
cubemap_slam_add_end_to_end(slam_system slam_system_test.cc 900)

cubemap_slam_add_test(libcubemap_slam/place_recognition place_recognition_test.cc)
target_compile_definitions(test_libcubemap_slam_place_recognition PRIVATE
  CUBEMAP_DEFAULT_VOCABULARY="${PROJECT_SOURCE_DIR}/data/vocabulary/orb_k10_l4.cmvoc")

# Relocalization end to end (rendered room walks with a gap, a covered lens, another scene).
cubemap_slam_add_end_to_end(relocalization relocalization_test.cc 900 GROUPS "Relocalization.*")

cubemap_slam_add_test(libcubemap_slam/loop_closing loop_closing_test.cc)
cubemap_slam_add_test(libcubemap_slam/merge_reach merge_reach_test.cc)
# Loop detection, verification and closing on a hand-built map of a circular walk.
cubemap_slam_add_test(libcubemap_slam/loop_units loop_units_test.cc)
target_link_libraries(test_libcubemap_slam_loop_units PRIVATE cubemap_slam_test_views)
# The tracker's states on the same hand-built map.
cubemap_slam_add_test(libcubemap_slam/tracker tracker_test.cc)
target_link_libraries(test_libcubemap_slam_tracker PRIVATE cubemap_slam_test_views)
# The local map, keyframe matching and the stream initializer on the same hand-built map.
cubemap_slam_add_test(libcubemap_slam/tracking_map_units tracking_map_units_test.cc)
target_link_libraries(test_libcubemap_slam_tracking_map_units PRIVATE cubemap_slam_test_views)
# Relocalization on the same hand-built map.
cubemap_slam_add_test(libcubemap_slam/relocalizer relocalizer_test.cc)
target_link_libraries(test_libcubemap_slam_relocalizer PRIVATE cubemap_slam_test_views)

# Map files: a short rendered walk mapped, saved, loaded and localized in (about 15 s).
# One process: its tests share one rendered walk and the map built from it.
cubemap_slam_add_test(libcubemap_slam/map_file ONE_PROCESS map_file_test.cc)
target_compile_definitions(test_libcubemap_slam_map_file PRIVATE
  CUBEMAP_DEFAULT_VOCABULARY="${PROJECT_SOURCE_DIR}/data/vocabulary/orb_k10_l4.cmvoc")

# Map merging: two maps of a short rendered walk, built apart, merged (about 10 s).
cubemap_slam_add_test(libcubemap_slam/map_merging map_merging_test.cc)
target_compile_definitions(test_libcubemap_slam_map_merging PRIVATE
  CUBEMAP_DEFAULT_VOCABULARY="${PROJECT_SOURCE_DIR}/data/vocabulary/orb_k10_l4.cmvoc")

# Loop closing end to end (a rendered block loop and a straight street, about 3 minutes).
cubemap_slam_add_end_to_end(loop_closing_end_to_end loop_closing_end_to_end_test.cc 1200
                            GROUPS "LoopClosingEndToEnd.Closes*")
