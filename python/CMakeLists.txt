# msfam._core — pybind11 bindings to msfam::sim (python/src/core.cpp), built when
# pybind11 is found (Debian: pybind11-dev, python3-dev; MSFAM_BUILD_PYTHON=OFF skips).
# The build tree gets an importable package in ${PROJECT_BINARY_DIR}/python/msfam: the
# readers (python/msfam/*.py, copied at build time) with _core beside them, so
# PYTHONPATH=build/python gives both. Installed into share/msfam/python/msfam.
option(MSFAM_BUILD_PYTHON "Build the Python bindings msfam._core if pybind11 is found" ON)
if(NOT MSFAM_BUILD_PYTHON)
  return()
endif()
# Debian's interpreter (it has numpy, h5py); FindPython would otherwise take the first
# python3 on PATH.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3 COMPONENTS Interpreter Development.Module QUIET)
if(Python_FOUND)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG QUIET)
endif()
if(NOT pybind11_FOUND)
  message(STATUS "msfam: pybind11 or Python development files not found: no msfam._core")
  return()
endif()
message(STATUS "msfam: Python bindings msfam._core for ${Python_EXECUTABLE}")

# A shared module links the static msfam::sim: its code must be position independent.
set_target_properties(msfam_sim PROPERTIES POSITION_INDEPENDENT_CODE ON)
set(MSFAM_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/msfam)
pybind11_add_module(msfam_core MODULE src/core.cpp)
set_target_properties(msfam_core PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${MSFAM_PYTHON_PACKAGE_DIR}
                      POSITION_INDEPENDENT_CODE ON)
target_link_libraries(msfam_core PRIVATE msfam::sim msfam::warnings)
# The readers beside the module, copied on every build (plain files; a target without
# outputs always runs, so an edited reader reaches the build tree).
add_custom_target(msfam_python_package ALL
                  COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_CURRENT_SOURCE_DIR}/msfam
                          ${MSFAM_PYTHON_PACKAGE_DIR}
                  COMMENT "msfam: Python package in ${MSFAM_PYTHON_PACKAGE_DIR}")
add_dependencies(msfam_python_package msfam_core)
set(MSFAM_HAVE_PYTHON_CORE ON PARENT_SCOPE)
install(TARGETS msfam_core LIBRARY DESTINATION ${CMAKE_INSTALL_DATADIR}/msfam/python/msfam)
