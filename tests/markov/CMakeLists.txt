# Tests for markov/ (fast: a few seconds in total). The model-level tests link the library
# only; cli_test.sh drives the msfam binary end to end (exit codes, files, JSON) and needs
# /usr/bin/python3 with h5py (python3-h5py, installed by tools/install-deps.sh).
add_executable(test_markov test_tapping.cpp test_chain.cpp)
target_link_libraries(test_markov PRIVATE msfam::markov GTest::gtest_main msfam::warnings)
gtest_discover_tests(test_markov PROPERTIES LABELS markov)

add_test(NAME markov_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:msfam>)
set_tests_properties(markov_cli PROPERTIES LABELS markov)

# Long validation (about a minute): `ctest -L long`.
add_executable(test_markov_long test_markov_long.cpp)
target_link_libraries(test_markov_long PRIVATE msfam::markov GTest::gtest_main msfam::warnings)
# One label only: a list ("markov;long") is flattened by gtest_discover_tests to its first
# element, which would put these runs into the default suite.
gtest_discover_tests(test_markov_long PROPERTIES LABELS long)
