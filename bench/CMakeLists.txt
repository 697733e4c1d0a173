# bench/ — the experiments layer (sweeps, reproduce, reports) and the refshape executable;
# bench/perf — Google Benchmark programs.
execute_process(
  COMMAND git -C ${PROJECT_SOURCE_DIR} describe --always --dirty --abbrev=12
  OUTPUT_VARIABLE REFSHAPE_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT REFSHAPE_GIT_REVISION)
  set(REFSHAPE_GIT_REVISION "unknown")
endif()
configure_file(cli/version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/version.h @ONLY)

add_executable(refshape cli/main.cc)
target_include_directories(refshape PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(refshape PRIVATE refshape::sim CLI11::CLI11 refshape::warnings)
set_target_properties(refshape PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

if(REFSHAPE_BUILD_BENCH)
  add_subdirectory(perf)
endif()
