# FindNauty — Debian's libnauty2-dev (nauty 2.8) has no CMake config.
# Defines Nauty::Nauty. Debian splits the headers: nauty.h lives in the multiarch include
# dir (include/<arch>/nauty), the others in include/nauty. find_path searches
# include/${CMAKE_LIBRARY_ARCHITECTURE} itself once a language is enabled; the explicit
# suffix and the hint from the library's location cover prefixes it would not search.
find_library(Nauty_LIBRARY NAMES nauty)
set(_nauty_hints "")
if(Nauty_LIBRARY)
  # <prefix>/lib/<arch>/libnauty.so -> <prefix>/include
  get_filename_component(_nauty_libdir "${Nauty_LIBRARY}" DIRECTORY)
  list(APPEND _nauty_hints "${_nauty_libdir}/../include" "${_nauty_libdir}/../../include")
endif()
set(_nauty_suffixes nauty)
if(CMAKE_LIBRARY_ARCHITECTURE)
  list(APPEND _nauty_suffixes ${CMAKE_LIBRARY_ARCHITECTURE}/nauty)
endif()
find_path(Nauty_INCLUDE_DIR nauty.h HINTS ${_nauty_hints} PATH_SUFFIXES ${_nauty_suffixes})
find_path(Nauty_AUX_INCLUDE_DIR nausparse.h HINTS ${_nauty_hints} PATH_SUFFIXES nauty)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Nauty REQUIRED_VARS Nauty_INCLUDE_DIR Nauty_AUX_INCLUDE_DIR Nauty_LIBRARY)
if(Nauty_FOUND AND NOT TARGET Nauty::Nauty)
  add_library(Nauty::Nauty UNKNOWN IMPORTED)
  set_target_properties(Nauty::Nauty PROPERTIES
    IMPORTED_LOCATION "${Nauty_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${Nauty_INCLUDE_DIR};${Nauty_AUX_INCLUDE_DIR}")
endif()
