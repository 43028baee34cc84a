find_package(benchmark REQUIRED)
add_executable(bench_filter bench_filter.cpp)
target_link_libraries(bench_filter PRIVATE kinfilter_core benchmark::benchmark)
target_compile_definitions(bench_filter PRIVATE
  KINFILTER_DATA_DIR="${KINFILTER_DATA}")

add_executable(bench_multi_filter bench_multi_filter.cpp)
target_link_libraries(bench_multi_filter PRIVATE kinfilter_core benchmark::benchmark)
target_compile_definitions(bench_multi_filter PRIVATE
  KINFILTER_DATA_DIR="${KINFILTER_DATA}")
