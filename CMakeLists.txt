# demla: bonded DEM validated against upper-bound limit analysis.
# One project; library targets demla::text (header-only, shared), demla::la, demla::dem, demla::compare
# and the app `demla`.
cmake_minimum_required(VERSION 3.25)
project(demla VERSION 0.1.0 DESCRIPTION "Bonded DEM vs log-spiral limit analysis for cliffs"
        LANGUAGES C CXX)  # C: FindHDF5 probes its C wrapper

option(DEMLA_BUILD_TESTS "Build the GoogleTest suites" ON)
option(DEMLA_BUILD_BENCH "Build the benchmarks under bench/" ON)
option(DEMLA_WARNINGS_AS_ERRORS "Treat compiler warnings as errors (on in CI)" OFF)
option(DEMLA_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(DEMLA_THREADS "Run the DEM step loop on Scene::threads threads (OFF: always one)" ON)
option(DEMLA_NATIVE "Compile for the host CPU (-march=native)" OFF)
option(DEMLA_PYTHON "Build the Python module demla (pybind11) when Python 3 and pybind11 are found" ON)
# The interpreter the module is built for: Debian's, whose python3-numpy, -h5py and -pandas
# the module's Python part uses (a pyenv or venv python3 earlier in PATH would not see them).
set(DEMLA_PYTHON_EXECUTABLE "/usr/bin/python3" CACHE FILEPATH "Python interpreter of the demla module")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Every dependency comes from Debian (see ../shared/TOOLCHAIN.md and scripts/deps.sh).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)

# The Python module links the static libraries into a shared object: they are compiled as
# position-independent code (with -fno-semantic-interposition, cmake/DemlaOptions.cmake, so
# that the engine's calls are inlined as before).
if(DEMLA_PYTHON AND DEMLA_SANITIZE)
  # A sanitized extension module cannot be loaded by an uninstrumented python3.
  message(STATUS "demla: no Python module under DEMLA_SANITIZE")
  set(DEMLA_PYTHON OFF)
endif()
if(DEMLA_PYTHON)
  if(EXISTS "${DEMLA_PYTHON_EXECUTABLE}")
    set(Python3_EXECUTABLE "${DEMLA_PYTHON_EXECUTABLE}")
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG QUIET)
  if(Python3_FOUND AND pybind11_FOUND)
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
    message(STATUS "demla: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION}), pybind11 ${pybind11_VERSION}")
  else()
    message(STATUS "demla: no Python module (needs Debian python3-dev and pybind11-dev)")
    set(DEMLA_PYTHON OFF)
  endif()
endif()

include(cmake/DemlaOptions.cmake)


add_subdirectory(common)
add_subdirectory(limit_analysis)
add_subdirectory(dem)
add_subdirectory(compare)
if(DEMLA_PYTHON)
  add_subdirectory(python)
endif()
include(cmake/DemlaInstall.cmake)

if(DEMLA_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(DEMLA_BUILD_BENCH)
  add_subdirectory(bench)
endif()
