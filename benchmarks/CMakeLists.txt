find_package(benchmark REQUIRED)

add_executable(remap_benchmark remap_benchmark.cc)
target_link_libraries(remap_benchmark PRIVATE cubemap::cubemap benchmark::benchmark opencv_imgproc)
cubemap_enable_warnings(remap_benchmark)

if(CUBEMAP_BUILD_TESTS)
  # Runs each benchmark once so that they keep working; no time is asserted.
  add_test(NAME benchmarks/remap_smoke
           COMMAND remap_benchmark --benchmark_min_time=0.001 --benchmark_repetitions=1)
endif()
