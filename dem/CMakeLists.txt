# demla::dem — 2D bonded-disc DEM engine. HDF5 and toml++ are included by one .cpp each;
# must not depend on demla::la.
# I/O sources (HDF5 wrapper, run output, TOML scenes): h5.cpp is the only file including
# HDF5, scene_toml.cpp the only one including toml++.
set(DEMLA_DEM_IO_SOURCES src/h5.cpp)
demla_add_library(demla_dem ALIAS demla::dem SOURCES ${DEMLA_DEM_IO_SOURCES})
target_link_libraries(demla_dem PRIVATE hdf5::hdf5)
