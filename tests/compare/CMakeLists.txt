# Tests of demla::compare: one file per source file of compare/src, plus the conventions of
# the `demla` command line (test_cli.cpp) and its commands (test_cmd_<name>.cpp), run as the
# built binary.
demla_add_test(demla_compare_tests
  SOURCES
    test_process.cpp
    test_jobs.cpp
    test_gates.cpp
    test_report.cpp
    test_figures.cpp
    test_report_browser.cpp
    test_dem_profile.cpp
    test_dem_profile_figure.cpp
    test_comparison.cpp
    test_fronts_compare.cpp
    test_verdict.cpp
    test_ladder.cpp
    test_stability.cpp
    test_progress.cpp
    test_run_progress.cpp
    test_compare_run.cpp
    test_bound_report.cpp
  LIBS demla::compare nlohmann_json::nlohmann_json)

if(TARGET demla)
  demla_add_test(demla_cli_tests
    SOURCES test_cli.cpp test_cmd_biaxial.cpp test_cmd_calibrate.cpp test_cmd_calibrate_study.cpp test_cmd_cliff.cpp test_cmd_compare.cpp test_cmd_tension.cpp
    LIBS demla::compare nlohmann_json::nlohmann_json)
  target_compile_definitions(demla_cli_tests PRIVATE DEMLA_BINARY="$<TARGET_FILE:demla>")
  add_dependencies(demla_cli_tests demla)
endif()

# The job lists on a real scheduler (scripts/slurm_ladder.sh): a one-node Slurm started on
# this machine, the small ladder and a tiny calibration sweep run on the local pool and as
# Slurm job arrays, the results compared. About 1.5 to 2 minutes on 2 cores, all of them:
# alone (RUN_SERIAL). Exit 77, a skip, when not root or when slurm-wlm and munge cannot be
# installed; `ctest -LE slurm` leaves it out. Not under the sanitizers (too slow).
if(TARGET demla AND NOT DEMLA_SANITIZE)
  add_test(NAME Slurm.LadderAndSweepGiveTheLocalPoolsResults
           COMMAND ${CMAKE_COMMAND} -E env DEMLA_BIN=$<TARGET_FILE:demla>
                   bash ${PROJECT_SOURCE_DIR}/scripts/slurm_ladder.sh ${PROJECT_BINARY_DIR}/test_scratch/slurm_ladder)
  set_tests_properties(Slurm.LadderAndSweepGiveTheLocalPoolsResults PROPERTIES
                       LABELS slurm RUN_SERIAL TRUE TIMEOUT 900 SKIP_RETURN_CODE 77)
endif()
