# Benchmarks: they print their figures (ratios measured in one run), they are not tests.
find_package(benchmark QUIET)
