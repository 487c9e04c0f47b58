# demla::dem — 2D bonded-disc DEM engine (the experiments built on it: experiments/). HDF5 and toml++ are included by one .cpp each;
# must not depend on demla::la.

# Engine core: data model, contact laws, neighbour search, integrator, monitors, protocols.
set(DEMLA_DEM_CORE_SOURCES
  src/scene.cpp
  src/generate.cpp
  src/bonding.cpp
  src/neighbour.cpp
  src/walls.cpp
  src/step.cpp
  src/parallel.cpp    # the step's teams of threads and their wait policy
  src/run.cpp
  src/monitors.cpp
  src/protocols.cpp
  src/stages.cpp      # the stage runner (protocols as stages of a scene file)
)

# I/O: TOML scene files, HDF5 output, XDMF, checkpoints (added by the I/O work).
set(DEMLA_DEM_IO_SOURCES
  src/h5.cpp          # the only file including HDF5
  src/scene_toml.cpp  # the only file including toml++
  src/output.cpp      # run files: series, snapshots, checkpoints, XDMF
  src/run_file.cpp    # run files read back: summary, series as CSV
  src/data_dir.cpp    # where the project's data (calibration, scenes, gates) is found
)

demla_add_library(demla_dem ALIAS demla::dem
  SOURCES ${DEMLA_DEM_CORE_SOURCES} ${DEMLA_DEM_IO_SOURCES})
set_target_properties(demla_dem PROPERTIES POSITION_INDEPENDENT_CODE ON)
# std::sqrt without errno bookkeeping: lets the force loops stay branch-free (no value changes).
# No contraction of a * b + c into fused multiply-adds (GCC's default under -march with FMA):
# the force pass's scalar and two-lane paths then give the same bits on every x86-64.
target_compile_options(demla_dem PRIVATE -fno-math-errno -ffp-contract=off)
target_link_libraries(demla_dem PRIVATE hdf5::hdf5 tomlplusplus::tomlplusplus)
# The project's data: installed as share/demla (DemlaInstall.cmake), else this source tree's.
include(GNUInstallDirs)
set_source_files_properties(src/data_dir.cpp PROPERTIES COMPILE_DEFINITIONS
  "DEMLA_DATA_INSTALL_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/demla\";DEMLA_DATA_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}/data\"")
target_link_libraries(demla_dem PRIVATE Threads::Threads)
if(DEMLA_THREADS)
  target_compile_definitions(demla_dem PRIVATE DEMLA_HAVE_THREADS=1)
endif()

# The experiments: protocols over the engine's public API (demla::experiments).
add_subdirectory(experiments)
