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
    test_ladder.cpp
    test_stability.cpp
    test_progress.cpp
    test_run_progress.cpp
    test_compare_run.cpp
    test_bound_report.cpp
  LIBS demla::compare nlohmann_json::nlohmann_json)

if(TARGET demla)
  demla_add_test(demla_cli_tests
    SOURCES test_cli.cpp test_cmd_biaxial.cpp test_cmd_calibrate.cpp test_cmd_calibrate_study.cpp test_cmd_cliff.cpp test_cmd_compare.cpp
    LIBS demla::compare nlohmann_json::nlohmann_json)
  target_compile_definitions(demla_cli_tests PRIVATE DEMLA_BINARY="$<TARGET_FILE:demla>")
  add_dependencies(demla_cli_tests demla)
endif()
