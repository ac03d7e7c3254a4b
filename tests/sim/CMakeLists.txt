add_executable(sim_tests
  test_potential.cpp
  test_minimize.cpp
  test_jamming.cpp
  test_symmetry.cpp
  test_enumeration.cpp
  test_shear.cpp
  test_branch.cpp
  test_cage.cpp
  test_transitions.cpp
  test_network_key.cpp
  test_families.cpp
  test_richness.cpp
  test_failure_modes.cpp
  test_audit.cpp
  test_contact_breaking.cpp
)
target_link_libraries(sim_tests PRIVATE msfam::sim GTest::gtest_main nlohmann_json::nlohmann_json msfam::warnings)
target_compile_definitions(sim_tests PRIVATE MSFAM_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
gtest_discover_tests(sim_tests PROPERTIES LABELS sim DISCOVERY_TIMEOUT 60)

# Command-line behaviour: exit codes, one-line errors, no half-written files.
add_test(NAME cli.bad_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.sh $<TARGET_FILE:msfam>)
set_tests_properties(cli.bad_input PROPERTIES LABELS "sim;cli")
add_test(NAME cli.map_slices COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_map_slices_cli.sh $<TARGET_FILE:msfam>)
set_tests_properties(cli.map_slices PROPERTIES LABELS "sim;cli")
add_test(NAME cli.shear COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_shear_cli.sh $<TARGET_FILE:msfam>)
set_tests_properties(cli.shear PROPERTIES LABELS "sim;cli")
add_test(NAME long.shear_n20 COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_shear_long.sh $<TARGET_FILE:msfam> 200)
set_tests_properties(long.shear_n20 PROPERTIES LABELS long TIMEOUT 14400)
add_test(NAME long.explore_n8 COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_explore_long.sh $<TARGET_FILE:msfam>)
set_tests_properties(long.explore_n8 PROPERTIES LABELS long TIMEOUT 7200)
add_test(NAME cli.family_graph COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_family_graph_cli.sh $<TARGET_FILE:msfam>)
set_tests_properties(cli.family_graph PROPERTIES LABELS "sim;cli")
add_test(NAME cli.catalog COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_catalog_cli.sh $<TARGET_FILE:msfam>)
set_tests_properties(cli.catalog PROPERTIES LABELS "sim;cli" TIMEOUT 600)
add_test(NAME long.catalog_seeds COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_catalog_cli.sh $<TARGET_FILE:msfam> "1 2 3 4 5 6")
set_tests_properties(long.catalog_seeds PROPERTIES LABELS long TIMEOUT 1200)
