# Benchmarks: they print their figures (ratios measured in one run), they are not tests.
find_package(benchmark QUIET)

# DEM step loop: ns per particle-step per component, 1 and 2 threads; bytes per disc at 1e6.
add_executable(demla_bench_dem_step dem_step.cpp)
target_link_libraries(demla_bench_dem_step PRIVATE demla::dem demla::options)
