find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

# The HTML report inlines Chart.js and three.js from Debian's libjs-chart.js and libjs-three.
find_file(CUBEMAP_CHART_JS chart.min.js PATHS /usr/share/javascript/chart.js NO_DEFAULT_PATH)
find_file(CUBEMAP_THREE_JS three.min.js PATHS /usr/share/javascript/three NO_DEFAULT_PATH)
find_file(CUBEMAP_ORBIT_JS OrbitControls.js PATHS /usr/share/javascript/three/examples/js/controls
          NO_DEFAULT_PATH)
if(NOT CUBEMAP_CHART_JS OR NOT CUBEMAP_THREE_JS OR NOT CUBEMAP_ORBIT_JS)
  message(WARNING "libjs-chart.js / libjs-three not found: `cubemap_slam report` will say so")
endif()
set(report_scripts_cc ${CMAKE_CURRENT_BINARY_DIR}/report_scripts.cc)
set(report_script_files)
foreach(f ${CUBEMAP_CHART_JS} ${CUBEMAP_THREE_JS} ${CUBEMAP_ORBIT_JS})
  if(f)
    list(APPEND report_script_files ${f})
  endif()
endforeach()
add_custom_command(
  OUTPUT ${report_scripts_cc}
  COMMAND ${CMAKE_COMMAND} -DOUT=${report_scripts_cc} -DCHART_JS=${CUBEMAP_CHART_JS}
          -DTHREE_JS=${CUBEMAP_THREE_JS} -DORBIT_JS=${CUBEMAP_ORBIT_JS}
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_report_scripts.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/cmake/embed_report_scripts.cmake ${report_script_files}
  COMMENT "Embedding the report's JavaScript libraries")

add_executable(cubemap_slam_cli
  cubemap_slam/main.cc
  cubemap_slam/memory_usage.cc
  cubemap_slam/demo_scene.cc
  cubemap_slam/image_files.cc
  cubemap_slam/progress.cc
  cubemap_slam/frame_source.cc
  cubemap_slam/camera_loading.cc
  cubemap_slam/run_command.cc
  cubemap_slam/run_outputs.cc
  cubemap_slam/eval_command.cc
  cubemap_slam/remap_command.cc
  cubemap_slam/synth_command.cc
  cubemap_slam/synth_rigs.cc
  cubemap_slam/vocab_command.cc
  cubemap_slam/calib_command.cc
  cubemap_slam/report_command.cc
  cubemap_slam/live_viewer.cc
  cubemap_slam/report_page.cc
  ${report_scripts_cc}
)
set_target_properties(cubemap_slam_cli PROPERTIES OUTPUT_NAME cubemap_slam)
target_include_directories(cubemap_slam_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cubemap_slam)
target_link_libraries(cubemap_slam_cli PRIVATE cubemap::cubemap cubemap::slam CLI11::CLI11
                                               nlohmann_json::nlohmann_json
                                               opencv_imgcodecs opencv_imgproc opencv_videoio
                                               opencv_highgui ${CMAKE_DL_LIBS})
# The default vocabulary of `run`: found beside the installed tool, else in the source tree.
target_compile_definitions(cubemap_slam_cli PRIVATE
  CUBEMAP_SOURCE_VOCABULARY="${PROJECT_SOURCE_DIR}/data/vocabulary/orb_k10_l4.cmvoc"
  CUBEMAP_INSTALLED_VOCABULARY="${CMAKE_INSTALL_DATADIR}/cubemap_slam/orb_k10_l4.cmvoc")
cubemap_enable_warnings(cubemap_slam_cli)
install(TARGETS cubemap_slam_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
