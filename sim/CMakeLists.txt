# msfam::sim — the simulator: shear-periodic cell, pair laws, energy/gradient/Hessian,
# minimizers, jamming protocols, exact jamming point, MS test, fingerprints,
# polarizations, enumeration catalogs.
add_library(msfam_sim
  potential.cpp
  minimize.cpp
  jamming.cpp
  jamming_point.cpp
  stability.cpp
  packing.cpp
  symmetry.cpp
  catalog.cpp
  enumerate.cpp
  richness.cpp
  shear.cpp
  transitions.cpp
  network_key.cpp
  family.cpp
  family_map.cpp
)
add_library(msfam::sim ALIAS msfam_sim)
target_include_directories(msfam_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(msfam_sim PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE fmt::fmt msfam::warnings Nauty::Nauty)
