add_executable(bench_shaper shaper_step_bench.cc strategy_step_bench.cc)
target_link_libraries(bench_shaper PRIVATE refshape::shaper benchmark::benchmark refshape::warnings)
set_target_properties(bench_shaper PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# The controller's own model (KDL), the embedded controller and the IK step, on a 7-DoF chain.
add_executable(bench_controller_model controller_model_bench.cc)
target_include_directories(bench_controller_model PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_controller_model PRIVATE refshape::sim benchmark::benchmark refshape::warnings)
set_target_properties(bench_controller_model PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# Rendering: frames per second of render (+ MP4 encode / PNG) at 640x480 and 1280x720.
add_executable(bench_render render_bench.cc)
target_link_libraries(bench_render PRIVATE refshape::render refshape::warnings)
set_target_properties(bench_render PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# A full control tick of the shipped robot in contact vs a bare Plant::Step of the same world.
add_executable(bench_tick tick_bench.cc)
target_compile_definitions(bench_tick PRIVATE REFSHAPE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_tick PRIVATE refshape::sim refshape::warnings)
set_target_properties(bench_tick PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# The peer benchmarks against MuJoCo (bench/README.md "Peer: MuJoCo"): built when the MuJoCo engine
# is (cmake/RefshapeMujoco.cmake, REFSHAPE_WITH_MUJOCO=AUTO|ON|OFF, found once for sim and here).
include(${PROJECT_SOURCE_DIR}/cmake/RefshapeMujoco.cmake)
if(REFSHAPE_MUJOCO_FOUND)
  add_executable(bench_peer_mujoco peer_mujoco_bench.cc)
  target_compile_definitions(bench_peer_mujoco PRIVATE REFSHAPE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(bench_peer_mujoco PRIVATE refshape::sim ${REFSHAPE_MUJOCO_LIBRARY} refshape::warnings)
  set_target_properties(bench_peer_mujoco PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  message(STATUS "bench_peer_mujoco: against MuJoCo (mjVERSION_HEADER ${REFSHAPE_MUJOCO_VERSION}, ${REFSHAPE_MUJOCO_LIBRARY})")
  # The renderer against MuJoCo's own (mjr_render) on the same recorded run (bench/README.md "Peer:
  # MuJoCo's renderer"). MuJoCo's GL library (OSMesa or EGL) is opened at run time in the child
  # that draws, so the program links no GL itself.
  add_executable(bench_render_peer render_peer_mujoco_bench.cc)
  target_compile_definitions(bench_render_peer PRIVATE REFSHAPE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(bench_render_peer SYSTEM PRIVATE ${REFSHAPE_MUJOCO_INCLUDE_DIR})
  target_link_libraries(bench_render_peer PRIVATE refshape::render ${REFSHAPE_MUJOCO_LIBRARY} ${CMAKE_DL_LIBS}
                        refshape::warnings)
  set_target_properties(bench_render_peer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
else()
  message(STATUS "bench_peer_mujoco: not built (no libmujoco-dev >= 2.2; optional)")
endif()
