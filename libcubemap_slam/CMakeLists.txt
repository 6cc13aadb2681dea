# libcubemap_slam: the SLAM system on top of libcubemap. Built up in later milestones.
add_library(cubemap_slam src/system_info.cc)
add_library(cubemap::slam ALIAS cubemap_slam)
set_target_properties(cubemap_slam PROPERTIES EXPORT_NAME slam)
target_include_directories(cubemap_slam PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(cubemap_slam PUBLIC cubemap::cubemap)
cubemap_enable_warnings(cubemap_slam)
