# Tests for msfam::graph: brute-force references for the functional-graph algorithms,
# hand-solved absorbing chains, SCC/closed-class structure, map and report files.
# All fast (seconds); the 10^6-state cases check that nothing recurses.
add_executable(graph_tests
  test_functional_graph.cpp
  test_stochastic_map.cpp
  test_family_graph.cpp
  test_orbit_report.cpp)
target_link_libraries(graph_tests PRIVATE msfam::graph msfam::io GTest::gtest_main msfam::warnings)
gtest_discover_tests(graph_tests)
