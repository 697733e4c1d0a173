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
