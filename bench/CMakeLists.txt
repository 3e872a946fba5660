find_package(benchmark REQUIRED)
add_executable(strata_bench bench_rays.cpp)
target_link_libraries(strata_bench PRIVATE strata_lib benchmark::benchmark)
