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

# The engine's build rules, for demla::dem and for a test build of the same sources with a law
# of its own (tests/dem: DEMLA_EXTRA_BOND_LAWS_HEADER, laws/bond_models.hpp).
# std::sqrt without errno bookkeeping: lets the force loops stay branch-free (no value changes).
# No contraction of a * b + c into fused multiply-adds (GCC's default under -march with FMA):
# the force pass's scalar and two-lane paths then give the same bits on every x86-64.
list(TRANSFORM DEMLA_DEM_CORE_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
set(DEMLA_DEM_CORE_SOURCES ${DEMLA_DEM_CORE_SOURCES} CACHE INTERNAL "the engine's sources")
set(DEMLA_DEM_DIR ${CMAKE_CURRENT_SOURCE_DIR} CACHE INTERNAL "the engine's folder")
function(demla_engine_rules target)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  # The contact laws (laws/: one header per law, the table of laws) are public headers.
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${DEMLA_DEM_DIR}/laws/include>)
  target_compile_options(${target} PRIVATE -fno-math-errno -ffp-contract=off)
  target_link_libraries(${target} PUBLIC demla::text PRIVATE Threads::Threads)
  if(DEMLA_THREADS)
    target_compile_definitions(${target} PRIVATE DEMLA_HAVE_THREADS=1)
  endif()
endfunction()

demla_add_library(demla_dem ALIAS demla::dem
  SOURCES ${DEMLA_DEM_CORE_SOURCES})
demla_engine_rules(demla_dem)

# The engine's files: scene files, run files (demla::io).
add_subdirectory(io)
# The experiments: protocols over the engine's public API (demla::experiments).
add_subdirectory(experiments)
