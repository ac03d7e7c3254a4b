# Tools for users: exports (msfam export), the Python package, the installed CMake package.
add_test(NAME cli.export COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_export_cli.sh $<TARGET_FILE:msfam>)
set_tests_properties(cli.export PROPERTIES LABELS "tools;cli" TIMEOUT 120)
add_test(NAME python.readers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_python.sh $<TARGET_FILE:msfam>)
set_tests_properties(python.readers PROPERTIES LABELS "tools;python" TIMEOUT 300)
add_test(NAME install.consumer
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install.consumer PROPERTIES LABELS "default;install" TIMEOUT 300)
