find_package(benchmark REQUIRED)

add_executable(remap_benchmark remap_benchmark.cc)
target_link_libraries(remap_benchmark PRIVATE cubemap::cubemap benchmark::benchmark opencv_imgproc)
cubemap_enable_warnings(remap_benchmark)
