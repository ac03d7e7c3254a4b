configure_file(msfam_version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/msfam_version.hpp @ONLY)

# msfam::io — HDF5 files, provenance, CLI plumbing shared by every subcommand.
add_library(msfam_io io/h5.cpp io/cli.cpp io/schema_checks.cpp)
add_library(msfam::io ALIAS msfam_io)
target_include_directories(msfam_io PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/msfam>)
target_link_libraries(msfam_io PUBLIC hdf5::hdf5 CLI11::CLI11 fmt::fmt
                      nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX PRIVATE msfam::warnings)

# msfam::catalog_io — catalog files of enumerate/merge (data/schema/catalog.md).
add_library(msfam_catalog_io io/catalog_file.cpp io/parameters.cpp)
add_library(msfam::catalog_io ALIAS msfam_catalog_io)
target_link_libraries(msfam_catalog_io PUBLIC msfam::io msfam::sim PRIVATE msfam::warnings)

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

)
add_executable(msfam msfam.cpp ${MSFAM_COMMAND_SOURCES})
target_link_libraries(msfam PRIVATE msfam::io msfam::catalog_io msfam::sim msfam::graph msfam::markov msfam::warnings)
# `msfam export --format gsd` runs tools/export_gsd.py (installed beside the binary in
# share/msfam, else found in the source tree).
target_compile_definitions(msfam PRIVATE MSFAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
