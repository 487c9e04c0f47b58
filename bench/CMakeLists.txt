# Benchmarks: they print their figures (ratios measured in one run), they are not tests.
find_package(benchmark QUIET)

# DEM step loop: ns per particle-step per component, 1 and 2 threads; bytes per disc at 1e6.
add_executable(demla_bench_dem_step dem_step.cpp)
target_link_libraries(demla_bench_dem_step PRIVATE demla::dem demla::options)

# Limit analysis: the paper's 10-failure sequence under several optimiser settings (errors
# against a tight reference, evaluations, wall times).
add_executable(demla_bench_la la_sequence.cpp)
target_link_libraries(demla_bench_la PRIVATE demla::la demla::options)

# Peer benchmark against LAMMPS: the demla side (bench/peer_lammps.sh drives it).
add_executable(demla_bench_peer peer_demla.cpp)
target_link_libraries(demla_bench_peer PRIVATE demla::dem demla::options)

# Stability charts (`demla bound --chart`): first failures per second, 1 thread and every core.
add_executable(demla_bench_la_chart la_chart.cpp)
target_link_libraries(demla_bench_la_chart PRIVATE demla::la demla::options)

# The biaxial test (paper, section 2.2): wall time, steps, peak t and phi at a few rates.
add_executable(demla_bench_biaxial biaxial.cpp)
target_link_libraries(demla_bench_biaxial PRIVATE demla::experiments)

# The calibration sweep (`demla calibrate`): one paper-sized test with its micromechanics, the
# disc count for other radius distributions, the --quick sweep and (--full) the 130-test sweep,
# against the targets (one test < 10 s, quick < 3 min, full < 10 min on 2 cores).
if(TARGET demla)
  add_executable(demla_bench_calibrate calibrate.cpp)
  target_link_libraries(demla_bench_calibrate PRIVATE demla::dem demla::compare)
  target_compile_definitions(demla_bench_calibrate PRIVATE DEMLA_BINARY="$<TARGET_FILE:demla>")
  add_dependencies(demla_bench_calibrate demla)
endif()

# The DEM cliff: a finished run's wall time, steps per phase and disc-steps per
# second, and the 2-thread speed-up of the bonded cliff from its prepared checkpoint.
add_executable(demla_bench_cliff cliff.cpp)
target_link_libraries(demla_bench_cliff PRIVATE demla::experiments demla::options nlohmann_json::nlohmann_json)

# Thread wait policy: the peer bed and a small bed on 1 and 2 threads, idle and with a busy
# loop on one core, per spin time of the waits; the idle speed-up and the busy ratio side by side.
add_executable(demla_bench_threads threads.cpp)
target_link_libraries(demla_bench_threads PRIVATE demla::dem)

# Where a cliff sequence's time goes: preparation, lowering steps, bisections, onsets, follows
# to rest, record (wall seconds, DEM steps, ns per disc-step), next to each failure's results.
add_executable(demla_bench_cliff_phases cliff_phases.cpp)
target_link_libraries(demla_bench_cliff_phases PRIVATE demla::experiments demla::options)
