# demla::experiments — the experiments over the engine's public API: the biaxial test, the
# micro-macro calibration, the cliff of figure 20 and its weathering. The engine (demla::dem)
# knows nothing of them.
demla_add_library(demla_experiments ALIAS demla::experiments
  SOURCES
    src/biaxial.cpp      # the biaxial test: read-outs and loading phases
    src/calibration.cpp  # micro-macro calibration mathematics (fits, laws, c_lim, inverse map)
    src/expansion.cpp    # the expansion method: discs grown in stages to equilibrium
    src/cliff.cpp        # the cliff of figure 20 as a staged scene, its weathering
)
set_target_properties(demla_experiments PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(demla_experiments PUBLIC demla::dem demla::io)
# Boost.Math (Student t quantiles) stays out of the public headers.
target_link_libraries(demla_experiments PRIVATE Boost::headers)
