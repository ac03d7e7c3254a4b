# msfam::sim — the simulator: shear-periodic cell, pair laws, energy/gradient/Hessian,
# minimizers, jamming protocols, exact jamming point, MS test, fingerprints,
# polarizations, enumeration catalogs.
add_library(msfam_sim
  potential.cpp
  minimize.cpp
  jamming.cpp
  jamming_point.cpp
  stability.cpp
  audit.cpp
  packing.cpp
  symmetry.cpp
  catalog.cpp
  enumerate.cpp
  explore.cpp
  contact_breaking.cpp
  richness.cpp
  branch.cpp
  cage.cpp
  shear.cpp
  transitions.cpp
  network_key.cpp
  family.cpp
  family_map.cpp
)
add_library(msfam::sim ALIAS msfam_sim)
target_include_directories(msfam_sim PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/msfam>)
# Parallelism is over trials, start states and strains (OpenMP in the stages). Eigen
# would otherwise run its own OpenMP threads inside every dense product above its size
# threshold (e.g. the Gram matrix of an N = 32 jamming-point solve), spinning against
# the stage's threads: 4x slower per N = 32 trial when measured.
target_compile_definitions(msfam_sim PUBLIC EIGEN_DONT_PARALLELIZE)
target_link_libraries(msfam_sim PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE fmt::fmt msfam::warnings Nauty::Nauty)
