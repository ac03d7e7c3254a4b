# msfam::mpi — the stages that run over MPI ranks (tools/mpi/mpi.hpp), the one-process
# case when built without MPI or run without mpirun.
add_library(msfam_mpi mpi/mpi.cpp mpi/distributed.cpp)
add_library(msfam::mpi ALIAS msfam_mpi)
target_include_directories(msfam_mpi PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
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
add_executable(msfam msfam.cpp script.cpp ${MSFAM_COMMAND_SOURCES})
add_dependencies(msfam msfam_git_describe)
target_link_libraries(msfam PRIVATE msfam::io msfam::catalog_io msfam::mpi msfam::sim msfam::graph msfam::markov msfam::warnings)
# `msfam export --format gsd` and `msfam draw` run tools/export_gsd.py and
# tools/draw_packing.py (installed in share/msfam, else found in the source tree; tools/script.hpp).
target_compile_definitions(msfam PRIVATE MSFAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
