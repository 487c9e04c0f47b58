# Tests of demla::dem: one file per source file of dem/src.

# DEM I/O tests (HDF5 wrapper, output, TOML scenes); private include path for dem/src.
demla_add_test(demla_dem_io_tests
  SOURCES test_h5.cpp test_scene_toml.cpp
  LIBS demla::dem
  PRIVATE_INCLUDES ${PROJECT_SOURCE_DIR}/dem/src)
