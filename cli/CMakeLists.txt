# The `refshape` executable: main.cc parses and dispatches; each subcommand is cli/<name>_command.cc
# (command.h: the one pattern). The commands are a library so that tests can call them directly.
add_custom_target(refshape_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DPROJECT_VERSION=${PROJECT_VERSION}
          -DIN=${CMAKE_CURRENT_SOURCE_DIR}/version.h.in
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/version.h
          -P ${PROJECT_SOURCE_DIR}/cmake/GitRevision.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/version.h
  COMMENT "Stamping the git revision")

add_library(refshape_cli STATIC
  all_commands.cc
  shape_command.cc
  run_command.cc
  validate_command.cc
  sweep_command.cc
  render_command.cc
  reproduce_command.cc
  plot_command.cc
  compare_command.cc
  view_command.cc)
add_library(refshape::cli ALIAS refshape_cli)
add_dependencies(refshape_cli refshape_version)
target_include_directories(refshape_cli
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(refshape_cli
  PUBLIC refshape::io CLI11::CLI11
  PRIVATE refshape::experiments refshape::render refshape::sim refshape::sim_run refshape::warnings)
target_link_libraries(refshape_cli PRIVATE refshape::viewer)  # `refshape view`

add_executable(refshape main.cc)
target_include_directories(refshape PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_dependencies(refshape refshape_version)
target_link_libraries(refshape PRIVATE refshape::cli refshape::warnings)
set_target_properties(refshape PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# Installed as <prefix>/bin/refshape; the GL module it loads for rendering goes to
# <prefix>/lib/refshape/ (render/CMakeLists.txt).
install(TARGETS refshape RUNTIME DESTINATION bin)
# The data the installed tree reads (found from the executable or the Python module: sim/README.md).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/robots ${PROJECT_SOURCE_DIR}/scenarios DESTINATION share/refshape)
install(FILES ${PROJECT_SOURCE_DIR}/scripts/refshape_plot.py ${PROJECT_SOURCE_DIR}/scripts/plot_reproduce.py
        DESTINATION share/refshape/scripts)
