
find_package(opengv REQUIRED)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)

add_library(cubemap
  src/absolute_pose_estimation.cc
  src/bearing_correspondence.cc
  src/builtin_cameras.cc
  src/cube_face.cc
  src/cubemap_remapper.cc
  src/epipolar.cc
  src/essential_estimation.cc
  src/generalized_absolute_pose.cc
  src/generalized_relative_pose.cc
  src/inlier_metrics.cc
  src/key_value_file.cc
  src/lens_field_of_view.cc
  src/ocam_io.cc
  src/ocam_model.cc
  src/pixel_warp.cc
  src/pixel_warp_kernels.cc
  src/pose_recovery.cc
  src/rig_face_views.cc
  src/similarity3.cc
  src/similarity_estimation.cc
  src/triangulation.cc
  src/version.cc
  src/camera_models/camera_file.cc
  src/camera_models/camera_rig_file.cc
  src/camera_models/camera_model.cc
  src/camera_models/kannala_brandt.cc
  src/camera_models/model_comparison.cc
  src/camera_models/model_fitting.cc
  src/camera_models/radial_tangential.cc
)
add_library(cubemap::cubemap ALIAS cubemap)
set_target_properties(cubemap PROPERTIES EXPORT_NAME cubemap POSITION_INDEPENDENT_CODE ON)
target_compile_definitions(cubemap PRIVATE CUBEMAP_VERSION_STRING="${PROJECT_VERSION}")
target_include_directories(cubemap PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(cubemap
  PUBLIC Eigen3::Eigen opencv_core
  PRIVATE opencv_imgproc opengv Ceres::ceres yaml-cpp nlohmann_json::nlohmann_json)
cubemap_enable_warnings(cubemap)

install(TARGETS cubemap EXPORT cubemapTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/cubemap DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
