# demla::dem — 2D bonded-disc DEM engine (its files: io/; the experiments built on it: experiments/).
# Must not depend on demla::la.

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

demla_add_library(demla_dem ALIAS demla::dem
  SOURCES ${DEMLA_DEM_CORE_SOURCES})
set_target_properties(demla_dem PROPERTIES POSITION_INDEPENDENT_CODE ON)
# std::sqrt without errno bookkeeping: lets the force loops stay branch-free (no value changes).
# No contraction of a * b + c into fused multiply-adds (GCC's default under -march with FMA):
# the force pass's scalar and two-lane paths then give the same bits on every x86-64.
target_compile_options(demla_dem PRIVATE -fno-math-errno -ffp-contract=off)
target_link_libraries(demla_dem PUBLIC demla::text PRIVATE Threads::Threads)
if(DEMLA_THREADS)
  target_compile_definitions(demla_dem PRIVATE DEMLA_HAVE_THREADS=1)
endif()

# The engine's files: scene files, run files (demla::io).
add_subdirectory(io)
# The experiments: protocols over the engine's public API (demla::experiments).
add_subdirectory(experiments)
