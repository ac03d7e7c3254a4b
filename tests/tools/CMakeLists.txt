# Tools for users: exports (msfam export), the Python package, the installed CMake package.
add_test(NAME cli.export COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_export_cli.sh $<TARGET_FILE:msfam>)
set_tests_properties(cli.export PROPERTIES LABELS "tools;cli" TIMEOUT 120)
add_test(NAME python.readers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_python.sh $<TARGET_FILE:msfam>)
set_tests_properties(python.readers PROPERTIES LABELS "tools;python" TIMEOUT 300)
add_test(NAME install.consumer
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install.consumer PROPERTIES LABELS "default;install" TIMEOUT 300)
add_test(NAME cli.draw COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_draw_cli.sh $<TARGET_FILE:msfam>)
set_tests_properties(cli.draw PROPERTIES LABELS "tools;cli" TIMEOUT 600)
if(MSFAM_HAVE_PYTHON_CORE)
  add_test(NAME python.bindings
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_bindings.sh $<TARGET_FILE:msfam> ${PROJECT_BINARY_DIR}/python)
  set_tests_properties(python.bindings PROPERTIES LABELS "tools;python" TIMEOUT 300)
endif()
add_test(NAME cli.graph_export COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_graph_export.sh $<TARGET_FILE:msfam>)
set_tests_properties(cli.graph_export PROPERTIES LABELS "tools;cli" TIMEOUT 300)
add_test(NAME report.reproduce COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_reproduce.sh $<TARGET_FILE:msfam>)
set_tests_properties(report.reproduce PROPERTIES LABELS "tools;report" TIMEOUT 900)
# MPI runs (tools/mpi/): mpirun -np 1, 2, 3 = the serial run; failing and killed ranks.
# Always registered; it reports itself skipped (exit 77) without MPI or mpirun.
find_program(MSFAM_MPIRUN NAMES mpirun mpiexec)
if(NOT MSFAM_MPIRUN)
  set(MSFAM_MPIRUN mpirun)
endif()
if(MPI_CXX_FOUND)
  set(MSFAM_BUILT_WITH_MPI ON)
else()
  set(MSFAM_BUILT_WITH_MPI OFF)
endif()
add_test(NAME cli.mpi
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_mpi_cli.sh $<TARGET_FILE:msfam> ${MSFAM_MPIRUN} ${MSFAM_BUILT_WITH_MPI})
set_tests_properties(cli.mpi PROPERTIES LABELS "tools;cli;mpi" TIMEOUT 900 SKIP_RETURN_CODE 77)
