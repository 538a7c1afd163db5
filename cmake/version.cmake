# Writes DST from the template SRC with the git commit of SOURCE_DIR, at build time (not only at
# configure time), so that every binary's provenance names the commit it was built from.
# configure_file rewrites DST only when its content changes: an unchanged commit rebuilds nothing.
set(POLYSHEAR_GIT "unknown")
if(GIT_EXECUTABLE AND EXISTS "${SOURCE_DIR}/.git")
  execute_process(COMMAND "${GIT_EXECUTABLE}" describe --always --dirty --abbrev=10
                  WORKING_DIRECTORY "${SOURCE_DIR}"
                  OUTPUT_VARIABLE POLYSHEAR_GIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(POLYSHEAR_GIT STREQUAL "")
    set(POLYSHEAR_GIT "unknown")
  endif()
endif()
configure_file("${SRC}" "${DST}" @ONLY)
