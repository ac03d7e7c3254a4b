# FindNauty — Debian's libnauty2-dev (nauty 2.8) has no CMake config.
# Defines Nauty::Nauty. Debian splits the headers: nauty.h lives in the multiarch include dir.
find_path(Nauty_INCLUDE_DIR nauty.h PATH_SUFFIXES nauty x86_64-linux-gnu/nauty)
find_path(Nauty_AUX_INCLUDE_DIR nausparse.h PATH_SUFFIXES nauty)
find_library(Nauty_LIBRARY NAMES nauty)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Nauty REQUIRED_VARS Nauty_INCLUDE_DIR Nauty_AUX_INCLUDE_DIR Nauty_LIBRARY)
if(Nauty_FOUND AND NOT TARGET Nauty::Nauty)
  add_library(Nauty::Nauty UNKNOWN IMPORTED)
  set_target_properties(Nauty::Nauty PROPERTIES
    IMPORTED_LOCATION "${Nauty_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${Nauty_INCLUDE_DIR};${Nauty_AUX_INCLUDE_DIR}")
endif()
