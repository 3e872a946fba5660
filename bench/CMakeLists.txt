find_package(benchmark REQUIRED)
find_package(fmt REQUIRED)
add_executable(strata_bench bench_rays.cpp)
target_link_libraries(strata_bench PRIVATE strata_lib benchmark::benchmark fmt::fmt)

# The estimator study behind the README's tables and images (`make study`).
add_executable(strata_study study_estimators.cpp)
target_link_libraries(strata_study PRIVATE strata_lib fmt::fmt)

# The sampler study: relMSE against spp and at equal time (`make study-samplers`).
add_executable(strata_study_samplers study_samplers.cpp)
target_link_libraries(strata_study_samplers PRIVATE strata_lib fmt::fmt)

# The many-lights study: selectors at equal samples and time, the BVH's cost (`make study-lights`).
add_executable(strata_study_lights study_lights.cpp)
target_link_libraries(strata_study_lights PRIVATE strata_lib fmt::fmt)
