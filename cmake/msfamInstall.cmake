# install() rules and the exported CMake package (find_package(msfam)):
#   lib/libmsfam_*.a, include/msfam/{sim,graph,markov,io}/*.hpp, bin/msfam,
#   share/msfam/{export_gsd.py,draw_packing.py,python/msfam}, lib/cmake/msfam/{msfamConfig,msfamConfigVersion,msfamTargets}.cmake.
# Consumers include headers as "sim/potential.hpp" (include/msfam is on the include path).
include(CMakePackageConfigHelpers)
set(MSFAM_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/msfam)

set_target_properties(msfam_sim PROPERTIES EXPORT_NAME sim)
set_target_properties(msfam_graph PROPERTIES EXPORT_NAME graph)
set_target_properties(msfam_markov PROPERTIES EXPORT_NAME markov)
set_target_properties(msfam_io PROPERTIES EXPORT_NAME io)
set_target_properties(msfam_catalog_io PROPERTIES EXPORT_NAME catalog_io)
# msfam_warnings is a PRIVATE link of the static libraries: it appears in their link
# interface as $<LINK_ONLY:...>, so it must be in the export set (it carries no link items).
set_target_properties(msfam_warnings PROPERTIES EXPORT_NAME warnings)

install(TARGETS msfam_sim msfam_graph msfam_markov msfam_io msfam_catalog_io msfam_warnings
        EXPORT msfamTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/msfam)
install(TARGETS msfam EXPORT msfamTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(PROGRAMS tools/export_gsd.py tools/draw_packing.py DESTINATION ${CMAKE_INSTALL_DATADIR}/msfam)
# The readers draw_packing.py imports (it looks in share/msfam/python when installed).
install(DIRECTORY python/msfam DESTINATION ${CMAKE_INSTALL_DATADIR}/msfam/python
        FILES_MATCHING PATTERN "*.py")

foreach(_dir sim graph markov)
  install(DIRECTORY ${_dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/msfam/${_dir}
          FILES_MATCHING PATTERN "*.hpp" PATTERN "*.inc")
endforeach()
install(DIRECTORY io/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/msfam/io FILES_MATCHING PATTERN "*.hpp")
install(FILES ${PROJECT_BINARY_DIR}/io/msfam_version.hpp ${PROJECT_BINARY_DIR}/io/msfam_git.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/msfam)

install(EXPORT msfamTargets NAMESPACE msfam:: DESTINATION ${MSFAM_INSTALL_CMAKEDIR})
configure_package_config_file(cmake/msfamConfig.cmake.in ${PROJECT_BINARY_DIR}/msfamConfig.cmake
                              INSTALL_DESTINATION ${MSFAM_INSTALL_CMAKEDIR})
# 0.x: a minor version may break the interface.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/msfamConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/msfamConfig.cmake ${PROJECT_BINARY_DIR}/msfamConfigVersion.cmake
              cmake/FindNauty.cmake cmake/FindSuiteSparse.cmake
        DESTINATION ${MSFAM_INSTALL_CMAKEDIR})
