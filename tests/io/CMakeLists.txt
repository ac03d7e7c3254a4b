# Tests for msfam::io: every file format written and read back (round trip), and each
# file's dataset names and types against its data/schema/*.md.
add_executable(io_tests
  schema_doc.cpp
  test_trajectory_file.cpp
  test_families_file.cpp)
target_link_libraries(io_tests PRIVATE msfam::catalog_io msfam::io GTest::gtest_main msfam::warnings)
target_compile_definitions(io_tests PRIVATE MSFAM_SCHEMA_DIR="${PROJECT_SOURCE_DIR}/data/schema")
gtest_discover_tests(io_tests PROPERTIES LABELS io)
