add_test(NAME cli/remap
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/remap_test.sh $<TARGET_FILE:cubemap_slam_cli>
          ${CMAKE_CURRENT_BINARY_DIR}/remap_work ${CUBEMAP_SHARED_DATA_DIR})
set_tests_properties(cli/remap PROPERTIES TIMEOUT 300)
add_test(NAME cli/synth_eval
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/synth_eval_test.sh $<TARGET_FILE:cubemap_slam_cli>
          ${CMAKE_CURRENT_BINARY_DIR}/synth_eval_work)
set_tests_properties(cli/synth_eval PROPERTIES TIMEOUT 300)
add_test(NAME cli/run
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_test.sh $<TARGET_FILE:cubemap_slam_cli>
          ${CMAKE_CURRENT_BINARY_DIR}/run_work)
set_tests_properties(cli/run PROPERTIES TIMEOUT 600 LABELS end_to_end)
add_test(NAME cli/place
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/place_test.sh $<TARGET_FILE:cubemap_slam_cli>
          ${CMAKE_CURRENT_BINARY_DIR}/place_work)
set_tests_properties(cli/place PROPERTIES TIMEOUT 600 LABELS end_to_end)
find_package(nlohmann_json REQUIRED)
add_executable(fault_kit fault_kit.cc)
target_link_libraries(fault_kit PRIVATE opencv_imgcodecs opencv_imgproc opencv_core
                                        nlohmann_json::nlohmann_json)
add_test(NAME cli/faults
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/faults_test.sh $<TARGET_FILE:cubemap_slam_cli>
          $<TARGET_FILE:fault_kit> ${CMAKE_CURRENT_BINARY_DIR}/faults_work)
set_tests_properties(cli/faults PROPERTIES TIMEOUT 600 LABELS end_to_end)
add_executable(video_kit video_kit.cc)
target_link_libraries(video_kit PRIVATE opencv_videoio opencv_imgcodecs opencv_imgproc opencv_core)
add_test(NAME cli/video
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/video_test.sh $<TARGET_FILE:cubemap_slam_cli>
          $<TARGET_FILE:video_kit> ${CMAKE_CURRENT_BINARY_DIR}/video_work)
set_tests_properties(cli/video PROPERTIES TIMEOUT 600 LABELS end_to_end)
add_test(NAME cli/calib
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/calib_test.sh $<TARGET_FILE:cubemap_slam_cli>
          ${CMAKE_CURRENT_BINARY_DIR}/calib_work)
set_tests_properties(cli/calib PROPERTIES TIMEOUT 300)
add_test(NAME cli/rig
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/rig_test.sh $<TARGET_FILE:cubemap_slam_cli>
          ${CMAKE_CURRENT_BINARY_DIR}/rig_work)
set_tests_properties(cli/rig PROPERTIES TIMEOUT 600 LABELS end_to_end)
add_test(NAME cli/models
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/models_test.sh $<TARGET_FILE:cubemap_slam_cli>
          ${CMAKE_CURRENT_BINARY_DIR}/models_work)
set_tests_properties(cli/models PROPERTIES TIMEOUT 900 COST 900 LABELS end_to_end)
add_test(NAME cli/map
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/map_test.sh $<TARGET_FILE:cubemap_slam_cli>
          ${CMAKE_CURRENT_BINARY_DIR}/map_work ${PROJECT_SOURCE_DIR}/fuzz/corpus/vocabulary/k3_l2.cmvoc)
set_tests_properties(cli/map PROPERTIES TIMEOUT 600 LABELS end_to_end)
add_executable(screenshot_check screenshot_check.cc)
target_link_libraries(screenshot_check PRIVATE opencv_imgcodecs opencv_core)
add_test(NAME cli/report
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report_test.sh $<TARGET_FILE:cubemap_slam_cli>
          ${CMAKE_CURRENT_BINARY_DIR}/report_work $<TARGET_FILE:screenshot_check>)
set_tests_properties(cli/report PROPERTIES TIMEOUT 600 LABELS end_to_end)
add_test(NAME cli/viewer
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.sh $<TARGET_FILE:cubemap_slam_cli>
          ${CMAKE_CURRENT_BINARY_DIR}/viewer_work $<TARGET_FILE:screenshot_check>)
set_tests_properties(cli/viewer PROPERTIES TIMEOUT 600 LABELS end_to_end)
add_test(NAME cli/population
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/population_test.sh $<TARGET_FILE:cubemap_slam_cli>
          ${CMAKE_CURRENT_BINARY_DIR}/population_work ${PROJECT_SOURCE_DIR})
set_tests_properties(cli/population PROPERTIES TIMEOUT 900 COST 600 LABELS end_to_end)
# The population table's judgement itself (Python, numpy), on hand-made trajectories.
find_program(CUBEMAP_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME cli/population_table
  COMMAND ${CUBEMAP_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/scripts/population_table_test.py)
