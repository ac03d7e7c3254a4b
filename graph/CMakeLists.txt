# msfam::graph — transition graphs (periodic orbits, transients, basins), stochastic maps
# (SCCs, closed classes, absorption probabilities), the family graph, and the report of
# `msfam orbits`. docs/methods.md §7.
add_library(msfam_graph
  functional_graph.cpp
  stochastic_map.cpp
  family_graph.cpp
  family_placement.cpp
  transition_map.cpp
  orbit_report.cpp)
add_library(msfam::graph ALIAS msfam_graph)
target_include_directories(msfam_graph PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/msfam>)
target_link_libraries(msfam_graph
  PUBLIC Boost::boost
  PRIVATE Eigen3::Eigen SuiteSparse::SuiteSparse fmt::fmt msfam::warnings)
# No file formats here: map and orbits files are read and written by io/.
