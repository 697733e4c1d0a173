add_custom_target(refshape_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DPROJECT_VERSION=${PROJECT_VERSION}
          -DIN=${CMAKE_CURRENT_SOURCE_DIR}/cli/version.h.in
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/version.h
          -P ${PROJECT_SOURCE_DIR}/cmake/GitRevision.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/version.h
  COMMENT "Stamping the git revision")

# The sweep engine (`refshape sweep`): expansion, child runs, resume, summary. See sweep/sweep_command.h.
add_library(refshape_bench
  sweep/sweep_spec.cc
  sweep/run_summary.cc
  sweep/child_process.cc
  sweep/sweep_command.cc
  reproduce/report.cc)
add_library(refshape::bench ALIAS refshape_bench)
target_include_directories(refshape_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})  # "sweep/sweep_command.h"
target_link_libraries(refshape_bench PUBLIC refshape::sim PRIVATE refshape::warnings)



if(REFSHAPE_BUILD_BENCH)
  add_subdirectory(perf)
endif()

# `refshape render` (issue 5): the subcommand's options and runner, kept out of main.cc so that tests
# can call RunRenderCommand directly. main.cc wires it (see cli/render_command.h).
add_library(refshape_render_command STATIC cli/render_command.cc)
add_library(refshape::render_command ALIAS refshape_render_command)
target_include_directories(refshape_render_command PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(refshape_render_command
  PUBLIC refshape::render refshape::sim CLI11::CLI11 PRIVATE refshape::warnings)

add_executable(refshape cli/main.cc cli/commands.cc)
target_include_directories(refshape PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_dependencies(refshape refshape_version)
target_link_libraries(refshape PRIVATE refshape::bench refshape::render_command refshape::sim CLI11::CLI11
                                       refshape::warnings)
set_target_properties(refshape PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
