# Tests of demla::dem: one file per source file of dem/src.

# DEM I/O tests (demla::io: HDF5 wrapper, output, TOML scenes); private include paths for dem/src
# and dem/io/src.
demla_add_test(demla_dem_io_tests
  SOURCES test_h5.cpp test_scene_toml.cpp test_output.cpp test_run_file.cpp test_stages_cli.cpp
  LIBS demla::dem demla::io demla::compare
  PRIVATE_INCLUDES ${PROJECT_SOURCE_DIR}/dem/src ${PROJECT_SOURCE_DIR}/dem/io/src)
# test_output.cpp also runs the `demla` binary (restart in fresh processes, CLI errors).
add_dependencies(demla_dem_io_tests demla)
target_compile_definitions(demla_dem_io_tests PRIVATE DEMLA_BINARY="$<TARGET_FILE:demla>")

# DEM engine core: physics against analytic results, determinism, neighbour search.
demla_add_test(demla_dem_tests
  SOURCES test_scene.cpp test_laws.cpp test_generate.cpp test_neighbour.cpp test_walls.cpp
          test_step.cpp test_parallel.cpp test_run.cpp test_monitors.cpp test_protocols.cpp test_stages.cpp
  LIBS demla::dem demla::io demla::experiments
  PRIVATE_INCLUDES ${PROJECT_SOURCE_DIR}/dem/src)
if(DEMLA_THREADS)  # as the library: test_parallel.cpp checks what a build without threads does
  target_compile_definitions(demla_dem_tests PRIVATE DEMLA_HAVE_THREADS=1)
endif()


# A contact law added in dem/laws alone: the engine's sources built again with a test law in the
# table (test_law/elastic_bond.hpp through DEMLA_EXTRA_BOND_LAWS_HEADER), and its test.
add_library(demla_dem_with_test_law STATIC ${DEMLA_DEM_CORE_SOURCES})
target_include_directories(demla_dem_with_test_law
  PUBLIC ${DEMLA_DEM_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/test_law PRIVATE ${DEMLA_DEM_DIR}/src)
target_compile_definitions(demla_dem_with_test_law PUBLIC DEMLA_EXTRA_BOND_LAWS_HEADER="elastic_bond.hpp")
target_link_libraries(demla_dem_with_test_law PRIVATE demla::options)
demla_engine_rules(demla_dem_with_test_law)
demla_add_test(demla_dem_law_registry_tests
  SOURCES test_law_registry.cpp
  LIBS demla_dem_with_test_law)
