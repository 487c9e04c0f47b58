# Tests of demla::experiments: one file per source file of dem/experiments/src.

# The biaxial test's read-outs and loading phases, against closed forms and their own records.
demla_add_test(demla_experiments_tests
  SOURCES test_biaxial.cpp
  LIBS demla::experiments
  PRIVATE_INCLUDES ${PROJECT_SOURCE_DIR}/dem/src)

# The expansion method: the paper's specimen, determinism, refusals, the states made from it.
demla_add_test(demla_experiments_expansion_tests
  SOURCES test_expansion.cpp
  LIBS demla::experiments)

# The cliff of figure 20 on the small scene (one preparation of ~15 s shared by its tests).
demla_add_test(demla_experiments_cliff_tests
  SOURCES test_cliff.cpp
  LIBS demla::experiments)

# Calibration mathematics: fits against closed forms, Eigen's QR and Monte-Carlo coverage.
demla_add_test(demla_experiments_calibration_tests
  SOURCES test_calibration.cpp
  LIBS demla::experiments Eigen3::Eigen)

# The experiments' records (biaxial, tension, calibration: writer against reader, schema), and the
# calibration sweep's tests and fit rules in process.
demla_add_test(demla_experiments_record_tests
  SOURCES test_biaxial_record.cpp test_tension_record.cpp test_calibration_record.cpp test_calibration_fit.cpp
  LIBS demla::experiments)

# The records of a cliff run (cliff.json, the weathering's progress file): round trips, schema.
demla_add_test(demla_experiments_cliff_record_tests
  SOURCES test_cliff_record.cpp
  LIBS demla::experiments)

# The staged-run driver on the shipped staged scene, against run_stages and run().
demla_add_test(demla_experiments_driver_tests
  SOURCES test_driver.cpp
  LIBS demla::experiments)

# What an event of a weathering cliff did (crest on the rest profile, detached mass, kind), on
# built states.
demla_add_test(demla_experiments_cliff_events_tests
  SOURCES test_cliff_events.cpp
  LIBS demla::experiments)

# The direct tension test: a bonded lattice against t_mu / (2 r), the calibration specimen.
demla_add_test(demla_experiments_tension_tests
  SOURCES test_tension.cpp
  LIBS demla::experiments)

# The weathering fronts' damage and cliff-file keys, against the paper's eqs. 4-7.
demla_add_test(demla_experiments_weathering_fronts_tests
  SOURCES test_weathering_fronts.cpp
  LIBS demla::experiments)

# The cliff under the weathering fronts on the small scene (one preparation of ~15 s shared by
# its tests): zero speeds, the sharp transition's first years, threads and resume bit for bit.
demla_add_test(demla_experiments_cliff_fronts_tests
  SOURCES test_cliff_fronts.cpp
  LIBS demla::experiments)
