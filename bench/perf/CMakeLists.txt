add_executable(bench_shaper shaper_step_bench.cc strategy_step_bench.cc)
target_link_libraries(bench_shaper PRIVATE refshape::shaper benchmark::benchmark refshape::warnings)
set_target_properties(bench_shaper PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
