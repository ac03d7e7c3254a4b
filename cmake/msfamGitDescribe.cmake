# Script mode (cmake -P), run at every build by tools/CMakeLists.txt: writes OUT from IN
# with MSFAM_GIT_DESCRIBE = `git describe --always --dirty --tags` of SOURCE_DIR
# ("unknown" outside a git checkout, e.g. a source tarball). configure_file rewrites OUT
# only when the text changes, so an unchanged tree recompiles nothing.
execute_process(COMMAND git -C "${SOURCE_DIR}" describe --always --dirty --tags
                OUTPUT_VARIABLE MSFAM_GIT_DESCRIBE RESULT_VARIABLE rc
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT rc EQUAL 0 OR MSFAM_GIT_DESCRIBE STREQUAL "")
  set(MSFAM_GIT_DESCRIBE "unknown")
endif()
configure_file("${IN}" "${OUT}" @ONLY)
