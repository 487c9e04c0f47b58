# demla::experiments — the experiments over the engine's public API: the biaxial test, the
# micro-macro calibration, the cliff of figure 20 and its weathering, and the driver that runs
# a staged scene with its file, progress and interrupt. The engine (demla::dem) knows nothing
# of them.
demla_add_library(demla_experiments ALIAS demla::experiments
  SOURCES
    src/biaxial.cpp              # the biaxial test: read-outs and loading phases
    src/biaxial_record.cpp       # its record (JSON), series, peak snapshot and figure scripts
    src/tension.cpp              # the direct tension test: grips on the biaxial specimen, the tensile strength
    src/tension_record.cpp       # its record (JSON): one writer, one reader
    src/calibration.cpp          # micro-macro calibration mathematics (fits, laws, c_lim, inverse map)
    src/calibration_fit.cpp      # the sweep's tests and fit rules, its outputs
    src/calibration_record.cpp   # the fit's record (calibration.json)
    src/calibration_studies.cpp  # the side studies: definitions and analyses
    src/expansion.cpp            # the expansion method: discs grown in stages to equilibrium
    src/cliff.cpp                # the cliff of figure 20 as a staged scene, its weathering
    src/cliff_events.cpp         # what an event did on its rest profile: crest, detached mass, kind
    src/cliff_record.cpp         # cliff.json and the weathering's progress file: one reader, one writer
    src/cliff_run.cpp            # a `demla cliff` run in a folder: preparation, weathering, resume
    src/weathering_fronts.cpp    # the weathering fronts: keys, damage at a point (eqs. 4-7)
    src/cliff_fronts.cpp         # the cliff under the fronts: chunks, onsets, events, retreat series
    src/driver.cpp               # the staged-run driver: run file, progress with ETA, interrupt
    src/scene_run.cpp            # `demla dem run`: a scene file run into a folder (checks, then the driver)
    src/sha256.cpp               # SHA-256 of a text (keys of runs and settings)
    src/record_json.cpp          # strict reading of the records' JSON (internal)
)
set_target_properties(demla_experiments PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(demla_experiments PUBLIC demla::dem demla::io)
# Boost.Math (Student t quantiles) and nlohmann_json (the records' JSON) stay out of the public
# headers: the records are read and written as text.
target_link_libraries(demla_experiments PRIVATE Boost::headers nlohmann_json::nlohmann_json)
