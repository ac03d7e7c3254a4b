# msfam::markov — master equations: the phenomenological tapping model (docs/methods.md §8), its
# parameter sweeps, and Markov chains estimated from simulated transitions.
# Headers expose nlohmann::json (parameters) and Eigen sparse types (chains): PUBLIC.
# UMFPACK (SuiteSparse) and OpenMP are used only inside the .cpp files: PRIVATE.
add_library(msfam_markov
  tapping.cpp
  sweep.cpp
  chain.cpp
)
add_library(msfam::markov ALIAS msfam_markov)
target_include_directories(msfam_markov PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/msfam>)
target_link_libraries(msfam_markov
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE SuiteSparse::SuiteSparse OpenMP::OpenMP_CXX fmt::fmt msfam::warnings)
