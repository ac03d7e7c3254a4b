# FindSuiteSparse — Debian 12 ships SuiteSparse 5.12 without CMake config files.
# Defines the imported target SuiteSparse::SuiteSparse (UMFPACK, CHOLMOD, SPQR and their
# ordering libraries), which Eigen's UmfPackSupport / CholmodSupport / SPQRSupport need.
find_path(SuiteSparse_INCLUDE_DIR umfpack.h PATH_SUFFIXES suitesparse)
set(_ss_components umfpack cholmod spqr amd colamd camd ccolamd suitesparseconfig)
set(SuiteSparse_LIBRARIES "")
foreach(_c IN LISTS _ss_components)
  find_library(SuiteSparse_${_c}_LIBRARY NAMES ${_c})
  list(APPEND SuiteSparse_LIBRARIES ${SuiteSparse_${_c}_LIBRARY})
  list(APPEND _ss_required SuiteSparse_${_c}_LIBRARY)
endforeach()
find_package(BLAS QUIET)
find_package(LAPACK QUIET)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(SuiteSparse REQUIRED_VARS SuiteSparse_INCLUDE_DIR ${_ss_required})
if(SuiteSparse_FOUND AND NOT TARGET SuiteSparse::SuiteSparse)
  add_library(SuiteSparse::SuiteSparse INTERFACE IMPORTED)
  set_target_properties(SuiteSparse::SuiteSparse PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${SuiteSparse_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${SuiteSparse_LIBRARIES};${LAPACK_LIBRARIES};${BLAS_LIBRARIES}")
endif()
