cmake_minimum_required(VERSION 3.25)
project(refshape VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(REFSHAPE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(REFSHAPE_BUILD_BENCH "Build the Google Benchmark programs" ON)
# libFuzzer targets (tests/fuzz/); needs clang, and the libraries compiled with
# -fsanitize=fuzzer-no-link (the `asan` preset). Off: the same targets replay their corpus only.
option(REFSHAPE_BUILD_FUZZ "Link the fuzz targets against libFuzzer (clang)" OFF)
if(REFSHAPE_BUILD_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "REFSHAPE_BUILD_FUZZ needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}: "
                      "use the asan preset, or set CMAKE_CXX_COMPILER=clang++-14")
endif()

# The Python module (python/): not under sanitizers (an instrumented module cannot load into python3).
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  option(REFSHAPE_BUILD_PYTHON "Build the Python module (python/; needs pybind11 and the Python 3 headers)" OFF)
else()
  option(REFSHAPE_BUILD_PYTHON "Build the Python module (python/; needs pybind11 and the Python 3 headers)" ON)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(RefshapeWarnings)
include(RefshapeDependencies)

# Where the shipped data (robots/, scenarios/) lives; the binary also looks next to itself.
set(REFSHAPE_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(io)
add_subdirectory(shaper)
add_subdirectory(run_folder)
add_subdirectory(sim)
add_subdirectory(render)
add_subdirectory(experiments)
add_subdirectory(viewer)
add_subdirectory(cli)
if(REFSHAPE_BUILD_PYTHON)
  add_subdirectory(python)
endif()
add_subdirectory(bench)

if(REFSHAPE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
