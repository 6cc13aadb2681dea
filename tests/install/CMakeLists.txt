# Installs the project into a temporary prefix and builds a consumer project against it
# with find_package(cubemap CONFIG REQUIRED): a program on cubemap::cubemap, and one running
# 30 rendered frames through cubemap::slam with the installed vocabulary. Not in a sanitized build: the consumer would
# link the sanitized library without the sanitizer's runtime.
if(CUBEMAP_SANITIZE)
  return()
endif()
add_test(NAME install/find_package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_check
    -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_install.cmake)
set_tests_properties(install/find_package_consumer PROPERTIES TIMEOUT 600)
