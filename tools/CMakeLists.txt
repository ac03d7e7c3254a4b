configure_file(msfam_version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/msfam_version.hpp @ONLY)
# msfam_git.hpp: `git describe` of the source tree, regenerated at every build (a target
# without outputs always runs; the file changes only when the description does).
add_custom_target(msfam_git_describe
                  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                          -DIN=${CMAKE_CURRENT_SOURCE_DIR}/msfam_git.hpp.in
                          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/msfam_git.hpp
                          -P ${PROJECT_SOURCE_DIR}/cmake/msfamGitDescribe.cmake
                  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/msfam_git.hpp
                  COMMENT "msfam: git describe")

# msfam::io — HDF5 files, provenance, CLI plumbing shared by every subcommand.
add_library(msfam_io io/h5.cpp io/cli.cpp io/schema_checks.cpp)
add_library(msfam::io ALIAS msfam_io)
add_dependencies(msfam_io msfam_git_describe)
target_include_directories(msfam_io PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/msfam>)
target_link_libraries(msfam_io PUBLIC hdf5::hdf5 CLI11::CLI11 fmt::fmt
                      nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX PRIVATE msfam::warnings)

# msfam::catalog_io — catalog files of enumerate/merge (data/schema/catalog.md) and map files
# of transitions, their slices and checkpoints (data/schema/map.md).
add_library(msfam_catalog_io io/catalog_file.cpp io/parameters.cpp io/map_file.cpp io/orbits_file.cpp)
add_library(msfam::catalog_io ALIAS msfam_catalog_io)
target_link_libraries(msfam_catalog_io PUBLIC msfam::io msfam::sim msfam::graph PRIVATE msfam::warnings)

# msfam::mpi — the stages that run over MPI ranks (tools/mpi/mpi.hpp), the one-process
# case when built without MPI or run without mpirun.
add_library(msfam_mpi mpi/mpi.cpp mpi/distributed.cpp)
add_library(msfam::mpi ALIAS msfam_mpi)
target_link_libraries(msfam_mpi PUBLIC msfam::catalog_io msfam::io PRIVATE msfam::warnings)
if(MPI_CXX_FOUND)
  target_link_libraries(msfam_mpi PRIVATE MPI::MPI_CXX)
  target_compile_definitions(msfam_mpi PRIVATE MSFAM_HAVE_MPI=1)
  message(STATUS "msfam: MPI runs enabled (MPI ${MPI_CXX_VERSION})")
else()
  message(STATUS "msfam: MPI not found; msfam runs as one process")
endif()

# One source file per subcommand; each registers itself with msfam::cli.
set(MSFAM_COMMAND_SOURCES
  cmd_bench.cpp
  bench_accuracy.cpp
  bench_saturation.cpp
  cmd_enumerate.cpp
  cmd_catalog.cpp
  cmd_master.cpp
  cmd_orbits.cpp
  cmd_transitions.cpp
  cmd_shear.cpp
  cmd_families.cpp
  cmd_family_graph.cpp
  cmd_export.cpp
  graph_export.cpp
  cmd_draw.cpp
)
add_executable(msfam msfam.cpp io/script.cpp ${MSFAM_COMMAND_SOURCES})
add_dependencies(msfam msfam_git_describe)
target_link_libraries(msfam PRIVATE msfam::io msfam::catalog_io msfam::mpi msfam::sim msfam::graph msfam::markov msfam::warnings)
# `msfam export --format gsd` and `msfam draw` run tools/export_gsd.py and
# tools/draw_packing.py (installed in share/msfam, else found in the source tree; io/script.hpp).
target_compile_definitions(msfam PRIVATE MSFAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
