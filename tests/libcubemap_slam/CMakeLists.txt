function(cubemap_slam_add_test name)
  cubemap_add_test(${name} ${ARGN})
  string(REPLACE "/" "_" target "test_${name}")
  target_link_libraries(${target} PRIVATE cubemap::slam)
endfunction()

cubemap_slam_add_test(libcubemap_slam/trajectory_evaluation trajectory_evaluation_test.cc)
cubemap_slam_add_test(libcubemap_slam/dataset dataset_test.cc)
cubemap_slam_add_test(libcubemap_slam/fisheye_renderer fisheye_renderer_test.cc)
