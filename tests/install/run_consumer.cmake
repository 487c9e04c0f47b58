# Install test: installs the build tree into a fresh prefix, checks the installed `demla`
# runs, then configures, builds and runs tests/install/consumer against the prefix with
# find_package(demla). Run by ctest as: cmake -DBUILD_DIR=... -DSOURCE_DIR=... -P this file.
set(work ${BUILD_DIR}/test_scratch/install)
file(REMOVE_RECURSE ${work})
set(prefix ${work}/prefix)

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

run_step("install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
foreach(f bin/demla include/demla/la/sequence.hpp include/demla/dem/step.hpp include/demla/compare/process.hpp
          lib/cmake/demla/demlaConfig.cmake lib/cmake/demla/demlaTargets.cmake)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${prefix}/${f}")
  endif()
endforeach()
run_step("installed demla --version" ${prefix}/bin/demla --version)
message(STATUS "installed demla --version: ${step_output}")

# The installed data, found from the installed program: a shipped cliff file copied out of
# the checkout runs with the project's calibration (P/share/demla/calibration/demla.txt).
foreach(f share/demla/calibration/demla.txt share/demla/calibration/demla.json share/demla/scenes/cliff-uniform-small.toml
          share/demla/gates/cliff-uniform-small.physics.toml)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${prefix}/${f}")
  endif()
endforeach()
file(MAKE_DIRECTORY ${work}/away)
file(COPY ${prefix}/share/demla/scenes/cliff-uniform-small.toml DESTINATION ${work}/away)
execute_process(COMMAND ${prefix}/bin/demla cliff ${work}/away/cliff-uniform-small.toml --stop-at-step 1 --no-figures
                        --out ${work}/away/out
                WORKING_DIRECTORY ${work}/away RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(FIND "${err}" "(calibration ${prefix}/share/demla/calibration/demla.txt)" at)
if(at EQUAL -1)
  message(FATAL_ERROR "the installed demla did not use the installed calibration (${rc}):\n${out}\n${err}")
endif()

# The installed Python module (when built): imported from the prefix alone, it finds the
# installed program and data, and computes.
if(PYTHON)
  set(ENV{PYTHONPATH} ${prefix}/${PYTHON_DIR})
  unset(ENV{DEMLA_DATA_DIR})
  run_step("installed python module" ${PYTHON} -c
           "import demla, sys; from pathlib import Path; p = Path(sys.argv[1]).resolve(); \
assert Path(demla.__file__).resolve().is_relative_to(p), demla.__file__; \
assert Path(demla.executable()).resolve() == p / 'bin' / 'demla', demla.executable(); \
assert demla.data_dir().resolve() == p / 'share' / 'demla', demla.data_dir(); \
print(demla.bound(34, 90).failures[0].c_over_gammaH)" ${prefix}
           WORKING_DIRECTORY ${work}/away)
  message(STATUS "installed python module: c/(gamma H) = ${step_output}")
endif()

run_step("configure consumer" ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/install/consumer -B ${work}/consumer
         -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release)
run_step("build consumer" ${CMAKE_COMMAND} --build ${work}/consumer)
run_step("run consumer" ${work}/consumer/consumer)
message(STATUS "${step_output}")
