# Tests of demla::dem: one file per source file of dem/src.

# DEM I/O tests (HDF5 wrapper, output, TOML scenes); private include path for dem/src.
demla_add_test(demla_dem_io_tests
  SOURCES test_h5.cpp test_scene_toml.cpp test_output.cpp test_run_file.cpp test_stages_cli.cpp
  LIBS demla::dem demla::compare
  PRIVATE_INCLUDES ${PROJECT_SOURCE_DIR}/dem/src)
# test_output.cpp also runs the `demla` binary (restart in fresh processes, CLI errors).
add_dependencies(demla_dem_io_tests demla)
target_compile_definitions(demla_dem_io_tests PRIVATE DEMLA_BINARY="$<TARGET_FILE:demla>")

# DEM engine core: physics against analytic results, determinism, neighbour search.
demla_add_test(demla_dem_tests
  SOURCES test_scene.cpp test_contact_law.cpp test_generate.cpp test_neighbour.cpp test_walls.cpp
          test_step.cpp test_parallel.cpp test_run.cpp test_monitors.cpp test_protocols.cpp test_stages.cpp
  LIBS demla::dem demla::experiments
  PRIVATE_INCLUDES ${PROJECT_SOURCE_DIR}/dem/src)
if(DEMLA_THREADS)  # as the library: test_parallel.cpp checks what a build without threads does
  target_compile_definitions(demla_dem_tests PRIVATE DEMLA_HAVE_THREADS=1)
endif()

