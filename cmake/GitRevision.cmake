# Run at build time (cmake -P): writes the version header from IN to OUT with the current git revision.
# configure_file only touches OUT when its content changes, so nothing rebuilds needlessly.
execute_process(
  COMMAND git -C ${SOURCE_DIR} describe --always --dirty --abbrev=12
  OUTPUT_VARIABLE REFSHAPE_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT REFSHAPE_GIT_REVISION)
  set(REFSHAPE_GIT_REVISION "unknown")
endif()
configure_file(${IN} ${OUT} @ONLY)
