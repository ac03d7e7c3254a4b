# Tests for msfam::graph: brute-force references for the functional-graph algorithms,
# hand-solved absorbing chains, SCC/closed-class structure, map and report files.
# All fast (seconds); the 10^6-state cases check that nothing recurses.
add_executable(graph_tests
  test_functional_graph.cpp
  test_stochastic_map.cpp
  test_stochastic_brute.cpp
  test_family_graph.cpp
  test_family_placement.cpp
  test_orbit_report.cpp)
target_link_libraries(graph_tests PRIVATE msfam::graph msfam::io msfam::catalog_io Eigen3::Eigen GTest::gtest_main
                      msfam::warnings)
gtest_discover_tests(graph_tests PROPERTIES LABELS graph)

# Long validation: many more seeds of the same brute-force comparisons (`ctest -L long`).
add_executable(graph_tests_long test_long.cpp)
target_link_libraries(graph_tests_long PRIVATE msfam::graph Eigen3::Eigen GTest::gtest_main
                      msfam::warnings)
gtest_discover_tests(graph_tests_long PROPERTIES LABELS "long;graph")

# End to end through the msfam binary; map files come from make_test_map (H5Writer).
add_executable(make_test_map make_test_map.cpp)
target_link_libraries(make_test_map PRIVATE msfam::graph msfam::io msfam::catalog_io msfam::warnings)
add_test(NAME graph_orbits_cli
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:msfam>
                 $<TARGET_FILE:make_test_map> ${PROJECT_SOURCE_DIR}/tools/plot_orbits.py)
set_tests_properties(graph_orbits_cli PROPERTIES LABELS graph)
