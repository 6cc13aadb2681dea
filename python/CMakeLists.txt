# The Python module `cubemap` (pybind11), built into ${CMAKE_BINARY_DIR}/python.
# Debian's interpreter is the one python3-numpy and python3-pybind11 are installed for: it is
# preferred to another python3 earlier on the PATH (pyenv, a virtualenv) unless one is named.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

pybind11_add_module(cubemap_python MODULE cubemap_python.cc)
set_target_properties(cubemap_python PROPERTIES
  OUTPUT_NAME cubemap
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(cubemap_python PRIVATE cubemap::cubemap)

set(CUBEMAP_PYTHON_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/python3/dist-packages"
    CACHE STRING "Where `make install` puts the Python module")
install(TARGETS cubemap_python LIBRARY DESTINATION ${CUBEMAP_PYTHON_INSTALL_DIR})

if(CUBEMAP_BUILD_TESTS)
  find_package(nlohmann_json REQUIRED)
  add_executable(python_reference_values ${PROJECT_SOURCE_DIR}/tests/python/reference_values.cc)
  target_link_libraries(python_reference_values PRIVATE cubemap::cubemap nlohmann_json::nlohmann_json)
  add_test(NAME python/pytest
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(python/pytest PROPERTIES
    TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;CUBEMAP_REFERENCE_VALUES=$<TARGET_FILE:python_reference_values>;CUBEMAP_SHARED_DATA_DEFAULT=${PROJECT_SOURCE_DIR}/../shared/data")
endif()
