find_package(CLI11 REQUIRED)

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
  cubemap_slam/vocab_command.cc
  cubemap_slam/calib_command.cc
)
set_target_properties(cubemap_slam_cli PROPERTIES OUTPUT_NAME cubemap_slam)
target_link_libraries(cubemap_slam_cli PRIVATE cubemap::cubemap cubemap::slam CLI11::CLI11
                                               opencv_imgcodecs opencv_imgproc opencv_videoio)
# The default vocabulary of `run`: found beside the installed tool, else in the source tree.
target_compile_definitions(cubemap_slam_cli PRIVATE
  CUBEMAP_SOURCE_VOCABULARY="${PROJECT_SOURCE_DIR}/data/vocabulary/orb_k10_l4.cmvoc"
  CUBEMAP_INSTALLED_VOCABULARY="${CMAKE_INSTALL_DATADIR}/cubemap_slam/orb_k10_l4.cmvoc")
cubemap_enable_warnings(cubemap_slam_cli)
install(TARGETS cubemap_slam_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
