# demla::io — the engine's files: scene files (TOML), run files (HDF5: series, snapshots,
# checkpoints, XDMF) and their read-back, the project's data folder, and text-file helpers. Headers
# keep the engine's include names (demla/dem/scene_io.hpp, output.hpp, run_file.hpp); the engine
# (demla::dem) does not depend on them. toml++ is included by toml_reader.cpp only, HDF5 by h5.cpp
# only.
demla_add_library(demla_io ALIAS demla::io
  SOURCES
    src/text_files.cpp      # atomic writes, whole-file reads, "did you mean" hints
    src/data_dir.cpp        # where the project's data (calibration, scenes, gates) is found
    src/toml_reader.cpp     # TOML: the scene reader and the flat entries of other config files
    src/scene_writer.cpp    # a Scene back to TOML, and flattened (the run file's scene attributes)
    src/particle_files.cpp  # a scene's particle file: CSV or HDF5
    src/h5.cpp              # the HDF5 wrapper
    src/output.cpp          # run files written: series, snapshots, checkpoints, XDMF
    src/run_file.cpp        # run files read back: summary, series as CSV
)
set_target_properties(demla_io PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(demla_io PUBLIC demla::dem demla::text PRIVATE hdf5::hdf5 tomlplusplus::tomlplusplus)
# The checkpoint walks the engine's own list of per-disc arrays (dem/src/disc_arrays.hpp).
target_include_directories(demla_io PRIVATE ${PROJECT_SOURCE_DIR}/dem/src)
# The project's data: installed as share/demla (DemlaInstall.cmake), else this source tree's.
include(GNUInstallDirs)
set_source_files_properties(src/data_dir.cpp PROPERTIES COMPILE_DEFINITIONS
  "DEMLA_DATA_INSTALL_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/demla\";DEMLA_DATA_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}/data\"")
# The engine's floating-point rules (dem/CMakeLists.txt): the series and checkpoints computed here
# keep the same bits as the engine's.
target_compile_options(demla_io PRIVATE -fno-math-errno -ffp-contract=off)
