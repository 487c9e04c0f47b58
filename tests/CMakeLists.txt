# GoogleTest suites: one test executable per library, one test file per source file.
include(GoogleTest)

# demla_add_test(<name> SOURCES ... LIBS ... [PRIVATE_INCLUDES ...]): a GoogleTest executable
# with the shared fixtures of tests/support, the repository root known as DEMLA_SOURCE_DIR
# (for data/), and ctest discovery.
function(demla_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;PRIVATE_INCLUDES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} demla::options GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support ${ARG_PRIVATE_INCLUDES})
  target_compile_definitions(${name} PRIVATE DEMLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             DEMLA_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

add_subdirectory(text)
add_subdirectory(la)
add_subdirectory(dem)
add_subdirectory(experiments)
add_subdirectory(compare)
add_subdirectory(install)
if(DEMLA_PYTHON)
  add_subdirectory(python)
endif()
