# cmake -DBUILD_DIR=... -DCONSUMER_SOURCE_DIR=... -DWORK_DIR=... -P check_install.cmake
file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "failed (${result}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
endfunction()

run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
if(NOT EXISTS "${prefix}/lib/cmake/cubemap/cubemapConfig.cmake" OR
   NOT EXISTS "${prefix}/lib/cmake/cubemap/cubemapConfigVersion.cmake" OR
   NOT EXISTS "${prefix}/include/cubemap/ocam_model.h" OR
   NOT EXISTS "${prefix}/include/cubemap_slam/slam_system.h" OR
   NOT EXISTS "${prefix}/share/cubemap_slam/orb_k10_l4.cmvoc")
  message(FATAL_ERROR "the install tree lacks the package config, headers or vocabulary")
endif()
run(${CMAKE_COMMAND} -S "${CONSUMER_SOURCE_DIR}" -B "${WORK_DIR}/consumer-build"
    "-DCMAKE_PREFIX_PATH=${prefix}" "-DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}")
run(${CMAKE_COMMAND} --build "${WORK_DIR}/consumer-build")
run("${WORK_DIR}/consumer-build/consumer")
run("${WORK_DIR}/consumer-build/slam_consumer")
