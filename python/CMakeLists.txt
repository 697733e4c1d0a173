# refshape's Python module (python/README.md): the package `refshape` = refshape/__init__.py (plain
# Python) + _refshape (pybind11, over the same libraries as the CLI). In the build tree it is
# assembled in <build>/python/refshape/ (PYTHONPATH=<build>/python); `cmake --install` puts it in
# <prefix>/lib/python3.X/dist-packages/refshape/, beside <prefix>/bin/refshape and the data in
# <prefix>/share/refshape/ (robots/, scenarios/, scripts/), which the module finds from its own file.
set(PYBIND11_FINDPYTHON ON)
if(NOT DEFINED Python_EXECUTABLE)
  set(Python_EXECUTABLE /usr/bin/python3)  # Debian's (numpy, pandas, pytest, matplotlib)
endif()
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)

# The libraries the module links are position-independent code (a shared object holds them); without
# semantic interposition that code is what -fPIE makes for the CLI (nothing is interposed).
foreach(lib refshape_io refshape_mesh_io refshape_shaper refshape_run_record refshape_run_folder refshape_sim refshape_sim_run refshape_render
            refshape_experiments)
  set_property(TARGET ${lib} PROPERTY POSITION_INDEPENDENT_CODE ON)
  set_property(TARGET ${lib} APPEND PROPERTY COMPILE_OPTIONS -fno-semantic-interposition)
endforeach()

set(REFSHAPE_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/refshape)
pybind11_add_module(refshape_python MODULE src/module.cc src/python_strategy.cc)
target_include_directories(refshape_python PRIVATE ${PROJECT_BINARY_DIR}/cli/generated)  # version.h
add_dependencies(refshape_python refshape_version)
target_link_libraries(refshape_python PRIVATE refshape::sim refshape::sim_run refshape::experiments refshape::run_folder
                      refshape::io refshape::shaper yaml-cpp)
set_target_properties(refshape_python PROPERTIES
  OUTPUT_NAME _refshape
  LIBRARY_OUTPUT_DIRECTORY ${REFSHAPE_PYTHON_PACKAGE_DIR})

# The package's Python files, copied beside the module at build time.
set(REFSHAPE_PYTHON_SOURCES refshape/__init__.py)
foreach(f IN LISTS REFSHAPE_PYTHON_SOURCES)
  add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/python/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${f} ${PROJECT_BINARY_DIR}/python/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${f})
  list(APPEND REFSHAPE_PYTHON_COPIES ${PROJECT_BINARY_DIR}/python/${f})
endforeach()
add_custom_target(refshape_python_files ALL DEPENDS ${REFSHAPE_PYTHON_COPIES})
add_dependencies(refshape_python refshape_python_files)

# Installed: the package where Debian's python3 looks under /usr/local (and under any prefix with
# PYTHONPATH=<prefix>/lib/python3.X/dist-packages).
set(REFSHAPE_PYTHON_INSTALL_DIR lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages/refshape
    CACHE STRING "Where cmake --install puts the Python package (relative to the prefix)")
install(TARGETS refshape_python LIBRARY DESTINATION ${REFSHAPE_PYTHON_INSTALL_DIR})
install(FILES ${REFSHAPE_PYTHON_SOURCES} DESTINATION ${REFSHAPE_PYTHON_INSTALL_DIR})
install(DIRECTORY examples/ DESTINATION share/refshape/python/examples FILES_MATCHING PATTERN "*.py")
# For tests/CMakeLists.txt (python_tests, python_install_test).
set(REFSHAPE_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "The python3 the module is built for")
