# demla::compare — DEM-vs-LA pairing, tolerance gates and reports; and the `demla` app.
# The library: process runner, jobs, comparison, ladder, stability suite, gates, report, figures,
# progress lines (of long commands, of DEM runs), one compare run from its inputs to its report
# (compare_run), and the limit-analysis calculator `demla bound` with its record (bound_report:
# demla::la has no JSON and no files of its own).
demla_add_library(demla_compare ALIAS demla::compare
  SOURCES
    src/process.cpp
    src/jobs.cpp
    src/gates.cpp
    src/report.cpp
    src/figures.cpp
    src/dem_profile.cpp
    src/dem_profile_figure.cpp
    src/comparison.cpp
    src/fronts_compare.cpp
    src/ladder.cpp
    src/verdict.cpp
    src/stability.cpp
    src/progress.cpp
    src/run_progress.cpp
    src/compare_run.cpp
    src/bound_report.cpp)
target_link_libraries(demla_compare PUBLIC demla::la demla::dem demla::io demla::experiments nlohmann_json::nlohmann_json)

# The command line: app/main.cpp plus one app/cmd_<name>.cpp per subcommand.
file(GLOB DEMLA_APP_COMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/cmd_*.cpp)
add_executable(demla app/main.cpp app/cli_util.cpp ${DEMLA_APP_COMMANDS})
target_link_libraries(demla PRIVATE demla::compare CLI11::CLI11 nlohmann_json::nlohmann_json
                      demla::options)
target_compile_definitions(demla PRIVATE DEMLA_VERSION="${PROJECT_VERSION}")
