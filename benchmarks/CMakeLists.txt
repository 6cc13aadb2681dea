find_package(benchmark REQUIRED)

add_executable(remap_benchmark remap_benchmark.cc)
target_link_libraries(remap_benchmark PRIVATE cubemap::cubemap benchmark::benchmark opencv_imgproc)
cubemap_enable_warnings(remap_benchmark)

add_executable(camera_models_benchmark camera_models_benchmark.cc)
target_link_libraries(camera_models_benchmark PRIVATE cubemap::cubemap benchmark::benchmark)
cubemap_enable_warnings(camera_models_benchmark)

find_package(opengv REQUIRED)
add_executable(two_view_benchmark two_view_benchmark.cc)
target_link_libraries(two_view_benchmark PRIVATE cubemap::cubemap benchmark::benchmark opengv)
cubemap_enable_warnings(two_view_benchmark)

add_executable(render_benchmark render_benchmark.cc)
target_link_libraries(render_benchmark PRIVATE cubemap::slam benchmark::benchmark)
cubemap_enable_warnings(render_benchmark)

add_executable(frontend_benchmark frontend_benchmark.cc)
target_link_libraries(frontend_benchmark PRIVATE cubemap::slam benchmark::benchmark)
cubemap_enable_warnings(frontend_benchmark)

add_executable(place_recognition_benchmark place_recognition_benchmark.cc)
target_link_libraries(place_recognition_benchmark PRIVATE cubemap::slam benchmark::benchmark)
target_compile_definitions(place_recognition_benchmark PRIVATE
  CUBEMAP_DEFAULT_VOCABULARY="${PROJECT_SOURCE_DIR}/data/vocabulary/orb_k10_l4.cmvoc")
cubemap_enable_warnings(place_recognition_benchmark)

if(CUBEMAP_BUILD_TESTS)
  # Runs each benchmark once so that they keep working; no time is asserted.
  add_test(NAME benchmarks/remap_smoke
           COMMAND remap_benchmark --benchmark_min_time=0.001 --benchmark_repetitions=1)
  add_test(NAME benchmarks/camera_models_smoke
           COMMAND camera_models_benchmark --benchmark_min_time=0.001)
  add_test(NAME benchmarks/two_view_smoke
           COMMAND two_view_benchmark --benchmark_min_time=0.001
                   --benchmark_filter=BM_MetricErrors|BM_EssentialRansac/sin_theta/n:500/outliers:10/refined|BM_OpenGvSacProblem/n:500/outliers:10)
  add_test(NAME benchmarks/two_view_report_smoke COMMAND two_view_benchmark --report 1)
  add_test(NAME benchmarks/frontend_smoke
           COMMAND frontend_benchmark --benchmark_min_time=0.001
                   --benchmark_filter=BM_RemapToRig/0|face:0/threads:1|BM_PeerProxyOrbOnFisheye/threads:1)
  add_test(NAME benchmarks/place_recognition_smoke
           COMMAND place_recognition_benchmark --benchmark_min_time=0.001
                   --benchmark_filter=BM_BowTransform|BM_DatabaseQuery)
  add_test(NAME benchmarks/render_smoke
           COMMAND render_benchmark --benchmark_min_time=0.001 --benchmark_filter=BM_RenderFrame/0)
endif()

add_executable(end_to_end_benchmark end_to_end_benchmark.cc)
target_link_libraries(end_to_end_benchmark PRIVATE cubemap::slam benchmark::benchmark opencv_features2d)
target_compile_definitions(end_to_end_benchmark PRIVATE
  CUBEMAP_DEFAULT_VOCABULARY="${PROJECT_SOURCE_DIR}/data/vocabulary/orb_k10_l4.cmvoc")
cubemap_enable_warnings(end_to_end_benchmark)
if(CUBEMAP_BUILD_TESTS)
  # 40 frames: the documented --frames option, the system's threads and the counters.
  add_test(NAME benchmarks/end_to_end_smoke COMMAND end_to_end_benchmark --frames 40)
  set_tests_properties(benchmarks/end_to_end_smoke PROPERTIES TIMEOUT 300)
  add_test(NAME benchmarks/end_to_end_rejects_bad_frames COMMAND end_to_end_benchmark --frames 1)
  set_tests_properties(benchmarks/end_to_end_rejects_bad_frames PROPERTIES WILL_FAIL TRUE)
endif()

add_executable(loop_closing_benchmark loop_closing_benchmark.cc)
target_link_libraries(loop_closing_benchmark PRIVATE cubemap::slam benchmark::benchmark)
target_compile_definitions(loop_closing_benchmark PRIVATE
  CUBEMAP_DEFAULT_VOCABULARY="${PROJECT_SOURCE_DIR}/data/vocabulary/orb_k10_l4.cmvoc")
cubemap_enable_warnings(loop_closing_benchmark)
if(CUBEMAP_BUILD_TESTS)
  add_test(NAME benchmarks/loop_closing_smoke
           COMMAND loop_closing_benchmark --benchmark_min_time=0.001
                   --benchmark_filter=BM_Sim3Solve|BM_EssentialGraph/100)
endif()

add_executable(bundle_adjustment_benchmark bundle_adjustment_benchmark.cc)
target_link_libraries(bundle_adjustment_benchmark PRIVATE cubemap::slam benchmark::benchmark)
cubemap_enable_warnings(bundle_adjustment_benchmark)
if(CUBEMAP_BUILD_TESTS)
  add_test(NAME benchmarks/bundle_adjustment_smoke
           COMMAND bundle_adjustment_benchmark --benchmark_min_time=0.001)
endif()
