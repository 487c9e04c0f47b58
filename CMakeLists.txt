# demla: bonded DEM validated against upper-bound limit analysis.
# One project; library targets demla::la, demla::dem, demla::compare and the app `demla`.
cmake_minimum_required(VERSION 3.25)
project(demla VERSION 0.1.0 DESCRIPTION "Bonded DEM vs log-spiral limit analysis for cliffs"
        LANGUAGES C CXX)  # C: FindHDF5 probes its C wrapper

option(DEMLA_BUILD_TESTS "Build the GoogleTest suites" ON)
option(DEMLA_BUILD_BENCH "Build the benchmarks under bench/" ON)
option(DEMLA_WARNINGS_AS_ERRORS "Treat compiler warnings as errors (on in CI)" OFF)
option(DEMLA_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(DEMLA_THREADS "Run the DEM step loop on Scene::threads threads (OFF: always one)" ON)
option(DEMLA_NATIVE "Compile for the host CPU (-march=native)" OFF)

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

include(cmake/DemlaOptions.cmake)

add_subdirectory(limit_analysis)
add_subdirectory(dem)
add_subdirectory(compare)
include(cmake/DemlaInstall.cmake)

if(DEMLA_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(DEMLA_BUILD_BENCH)
  add_subdirectory(bench)
endif()
