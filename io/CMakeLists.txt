# msfam::io — the owner of every file format (HDF5 through io/h5.hpp, schemas in
# data/schema/*.md), provenance, and the CLI plumbing shared by every subcommand. May
# include sim/ and graph/; sim/, graph/ and markov/ never include io/ (io/README.md).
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
add_library(msfam_io h5.cpp cli.cpp schema_checks.cpp)
add_library(msfam::io ALIAS msfam_io)
add_dependencies(msfam_io msfam_git_describe)
target_include_directories(msfam_io PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/msfam>)
target_link_libraries(msfam_io PUBLIC hdf5::hdf5 CLI11::CLI11 fmt::fmt
                      nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX PRIVATE msfam::warnings)

# msfam::catalog_io — catalog files of enumerate/merge (data/schema/catalog.md), map files
# of transitions, their slices and checkpoints (data/schema/map.md), orbits files, shear
# trajectory files (data/schema/trajectory.md), family maps (families.md) and family graphs
# (family_graph.md).
add_library(msfam_catalog_io catalog_file.cpp parameters.cpp map_file.cpp orbits_file.cpp trajectory_file.cpp
            families_file.cpp family_graph_file.cpp)
add_library(msfam::catalog_io ALIAS msfam_catalog_io)
target_link_libraries(msfam_catalog_io PUBLIC msfam::io msfam::sim msfam::graph PRIVATE msfam::warnings)
