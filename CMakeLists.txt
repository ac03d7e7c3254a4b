# msfam — mechanically stable packings of bidisperse disks under shear.
# One library target per folder (msfam::sim, msfam::graph, msfam::markov, msfam::io),
# one binary (tools/msfam) with subcommands; `cmake --install` installs them with a CMake
# package (find_package(msfam); cmake/msfamInstall.cmake). All dependencies come from
# Debian packages (tools/install-deps.sh installs them).
cmake_minimum_required(VERSION 3.20)
project(msfam VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)

option(MSFAM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MSFAM_BUILD_BENCHMARKS "Build Google Benchmark programs" ON)
# AddressSanitizer + UndefinedBehaviorSanitizer (tests/fuzz runs the readers under them):
# cmake --preset sanitize, or -DMSFAM_SANITIZE=ON. It instruments the readers and the CLI
# (msfam::io, msfam::catalog_io, msfam::graph, msfam::markov, the msfam binary); the
# physics library msfam::sim too only with MSFAM_SANITIZE_SIM=ON (its Eigen-heavy files
# take ~10 min each to compile with ASan on this project's 2-core machines).
option(MSFAM_SANITIZE "Build the readers and the CLI with -fsanitize=address,undefined" OFF)
option(MSFAM_SANITIZE_SIM "With MSFAM_SANITIZE: instrument msfam::sim as well" OFF)
set(MSFAM_FUZZ_MUTATIONS 2000 CACHE STRING "Mutations of the default fuzz ctest (tests/fuzz)")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(SuiteSparse REQUIRED)
find_package(Nauty REQUIRED)
# MPI (OpenMPI from Debian): `mpirun -np K msfam enumerate|transitions …` splits the work
# over ranks (tools/mpi/). Without it the binary is the same, one process.
option(MSFAM_MPI "Build the MPI runs of msfam when MPI is found" ON)
if(MSFAM_MPI)
  find_package(MPI COMPONENTS CXX)
endif()

# Warnings for our own targets only (no global flags).
add_library(msfam_warnings INTERFACE)
target_compile_options(msfam_warnings INTERFACE -Wall -Wextra -Wpedantic)
add_library(msfam::warnings ALIAS msfam_warnings)
# msfam_sanitize: the sanitizer flags, linked (build tree only) by the instrumented targets;
# the link option reaches every executable through their link interfaces.
add_library(msfam_sanitize INTERFACE)
if(MSFAM_SANITIZE)
  target_compile_options(msfam_sanitize INTERFACE -g -fsanitize=address,undefined -fno-omit-frame-pointer
                                                  -fno-sanitize-recover=undefined)
  target_link_options(msfam_sanitize INTERFACE -fsanitize=address,undefined)
endif()
function(msfam_sanitize target)
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:msfam_sanitize>)
endfunction()

add_subdirectory(sim)
add_subdirectory(graph)
add_subdirectory(markov)
add_subdirectory(io)
add_subdirectory(tools)
add_subdirectory(python)   # msfam._core bindings when pybind11 is found
foreach(t msfam_io msfam_catalog_io msfam_mpi msfam_graph msfam_markov msfam)
  msfam_sanitize(${t})
endforeach()
if(MSFAM_SANITIZE_SIM)
  msfam_sanitize(msfam_sim)
endif()

# install() rules and the exported package msfamConfig.cmake (find_package(msfam)).
include(msfamInstall)

if(MSFAM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(MSFAM_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
