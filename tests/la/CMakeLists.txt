# Tests of demla::la: one file per source file of limit_analysis/src, plus the command line
# (`demla bound`), run as a built binary.
demla_add_test(demla_la_tests
  SOURCES
    test_geometry.cpp
    test_moments.cpp
    test_intersect.cpp
    test_profile.cpp
    test_mechanism.cpp
    test_optimizer_nlopt.cpp
    test_critical.cpp
    test_sequence.cpp
    test_practice.cpp
    test_window.cpp
    test_fronts.cpp
    test_fronts_sequence.cpp
  LIBS demla::la Boost::headers
  PRIVATE_INCLUDES ${PROJECT_SOURCE_DIR}/limit_analysis/src)

if(TARGET demla)
  demla_add_test(demla_bound_cli_tests
    SOURCES test_cmd_bound.cpp
    LIBS nlohmann_json::nlohmann_json demla::compare)
  target_compile_definitions(demla_bound_cli_tests PRIVATE DEMLA_BINARY="$<TARGET_FILE:demla>")
  add_dependencies(demla_bound_cli_tests demla)
endif()
