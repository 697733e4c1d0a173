# Tests mirror the source folders. Each test program is registered with CTest through gtest_discover_tests.
include(GoogleTest)

function(refshape_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;ENV" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main refshape::warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    REFSHAPE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    REFSHAPE_BINARY="$<TARGET_FILE:refshape>")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  if(T_ENV)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ENVIRONMENT "${T_ENV}")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endif()
endfunction()

refshape_add_test(shaper_tests
  SOURCES shaper/switching_test.cc shaper/reference_shaper_test.cc shaper/golden_test.cc
          shaper/strategies_test.cc
  LIBS refshape::shaper)

# Counting allocations replaces the global operator new: keep it in its own program.
refshape_add_test(shaper_alloc_tests
  SOURCES shaper/no_allocation_test.cc
  LIBS refshape::shaper)
refshape_add_test(strategy_alloc_tests
  SOURCES shaper/strategies_no_allocation_test.cc
  LIBS refshape::shaper)

refshape_add_test(io_tests
  SOURCES io/yaml_reader_test.cc io/csv_test.cc io/config_archive_test.cc io/output_path_test.cc
          io/decimal_print_test.cc io/command_exit_test.cc
          io/file_read_test.cc
  LIBS refshape::io)

# The run folder: record, metrics, scene, writer, manifest, reader.
refshape_add_test(run_folder_tests
  SOURCES run_folder/metrics_test.cc run_folder/writer_test.cc run_folder/reader_test.cc
          run_folder/synthetic_run.cc run_folder/schema_test.cc
  LIBS refshape::run_folder refshape::shaper yaml-cpp)

refshape_add_test(sim_io_tests
  SOURCES sim/replay_test.cc sim/scenario_test.cc sim/sensor_model_test.cc sim/config_test.cc
          sim/robot_cache_test.cc sim/soft_tissue_test.cc
  LIBS refshape::sim)

refshape_add_test(cli_tests
  SOURCES cli/cli_test_util.cc cli/shape_cli_test.cc cli/run_cli_test.cc cli/limits_cli_test.cc
          cli/mesh_cli_test.cc cli/profile_cli_test.cc
  LIBS refshape::sim refshape::run_folder)
add_dependencies(cli_tests refshape)
# Fault tests: divergence, unwritable output, a full disk, damaged earlier output.
target_sources(cli_tests PRIVATE cli/fault_cli_test.cc)
target_sources(cli_tests PRIVATE cli/sweep_cli_test.cc)  # the sweep engine, scale-out, record levels
# Strict YAML (a key given twice, a second document) and numeric edges (sweep ranges, render frames).
target_sources(cli_tests PRIVATE cli/strict_input_cli_test.cc)
# Output paths (what refshape may replace: io/output_path.h) and interrupts (SIGINT/SIGTERM mid-work).
target_sources(cli_tests PRIVATE cli/output_cli_test.cc cli/signal_cli_test.cc)
# No GL outside rendering (/proc/self/maps), a new folder per run, `run --video` options.
target_sources(cli_tests PRIVATE cli/render_split_cli_test.cc)
# Profile messages, numeric edges, one rule for output folders and extensions, portable run folders.
target_sources(cli_tests PRIVATE cli/usability_cli_test.cc)

# The replay against an independent Python implementation of the law, on random logs it invents.
find_program(REFSHAPE_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT REFSHAPE_SYSTEM_PYTHON)
  find_program(REFSHAPE_SYSTEM_PYTHON NAMES python3 REQUIRED)
endif()
add_test(NAME replay_matches_independent_reference
  COMMAND ${REFSHAPE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/replay_reference_check.py
          $<TARGET_FILE:refshape> 40)
refshape_add_test(sim_plant_tests
  SOURCES sim/plant_test_util.cc sim/urdf_loader_test.cc sim/plant_test.cc sim/mesh_file_test.cc
  LIBS refshape::sim GTest::gmock)

# Counting allocations replaces the global operator new and Bullet's allocator: its own program.
refshape_add_test(sim_plant_alloc_tests
  SOURCES sim/plant_test_util.cc sim/plant_alloc_test.cc
  LIBS refshape::sim PkgConfig::BULLET)
# The controller's own model (KDL), the embedded PD controller, the differential IK, the trajectory,
# and the tick loop over them against a fake plant (no Bullet).
refshape_add_test(sim_model_tests
  SOURCES sim/robot_model_test.cc
  LIBS refshape::sim)
target_sources(sim_model_tests PRIVATE sim/controller_test.cc sim/ik_test.cc sim/trajectory_test.cc
                                       sim/tick_loop_test.cc)
# Counting allocations replaces the global operator new: its own program.
refshape_add_test(sim_model_alloc_tests
  SOURCES sim/model_alloc_test.cc
  LIBS refshape::sim)

# The whole simulated robot on the shipped model and scenarios: the physics validation.
refshape_add_test(sim_validation_tests
  SOURCES sim/simulation_test.cc sim/lump_test.cc sim/strategies_sim_test.cc
  LIBS refshape::sim)
# A strategy registered at run time by the test itself: its own program (it adds a name).
refshape_add_test(sim_registry_tests
  SOURCES sim/strategy_registry_test.cc
  LIBS refshape::sim)

# The engine-neutral world, the plant factory, the obstacle kinds; the MuJoCo plant when built.
refshape_add_test(sim_engine_tests
  SOURCES sim/plant_test_util.cc sim/engine_test.cc
  LIBS refshape::sim refshape::sim_run)
if(REFSHAPE_MUJOCO_FOUND)
  target_compile_definitions(sim_engine_tests PRIVATE REFSHAPE_HAVE_MUJOCO=1)
endif()

# The plant conformance suite, one instance per physics engine, and the cross-engine runs.
refshape_add_test(sim_conformance_tests
  SOURCES sim/plant_conformance_rig.cc sim/plant_conformance_test.cc sim/cross_engine_test.cc
  LIBS refshape::sim)
if(REFSHAPE_MUJOCO_FOUND)
  target_compile_definitions(sim_conformance_tests PRIVATE REFSHAPE_HAVE_MUJOCO=1)
endif()

# The sweep engine, against a fake `refshape run` (tests/experiments/fake_runner.cc) so that it needs no
# simulator; sweep_driver runs a whole sweep as its own process for the signal and SIGKILL tests.
add_executable(sweep_fake_runner experiments/fake_runner.cc)
target_link_libraries(sweep_fake_runner PRIVATE yaml-cpp ZLIB::ZLIB refshape::warnings)
set_target_properties(sweep_fake_runner PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
add_executable(sweep_driver experiments/sweep_driver.cc)
target_link_libraries(sweep_driver PRIVATE refshape::experiments refshape::warnings)
set_target_properties(sweep_driver PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
refshape_add_test(experiments_sweep_tests
  SOURCES experiments/sweep_spec_test.cc experiments/run_summary_test.cc experiments/sweep_test.cc
          experiments/summary_stats_test.cc experiments/fake_runner_in_process.cc
  LIBS refshape::experiments yaml-cpp ZLIB::ZLIB)
add_dependencies(experiments_sweep_tests sweep_fake_runner sweep_driver)
target_compile_definitions(experiments_sweep_tests PRIVATE
  SWEEP_FAKE_RUNNER="$<TARGET_FILE:sweep_fake_runner>"
  SWEEP_DRIVER="$<TARGET_FILE:sweep_driver>")
# The sweep folder shared by many processes and hosts: ownership, submissions, lock holders,
# leftovers, duplicates, the Slurm engine's job scripts (the real two-host cluster: .ci/run).
refshape_add_test(experiments_sweep_cluster_tests
  SOURCES experiments/sweep_cluster_test.cc cli/cli_test_util.cc
  LIBS refshape::experiments yaml-cpp ZLIB::ZLIB)
add_dependencies(experiments_sweep_cluster_tests sweep_fake_runner sweep_driver refshape)
target_compile_definitions(experiments_sweep_cluster_tests PRIVATE
  SWEEP_FAKE_RUNNER="$<TARGET_FILE:sweep_fake_runner>"
  SWEEP_DRIVER="$<TARGET_FILE:sweep_driver>")

# Under ASan, LeakSanitizer's own tracer was seen to crash (signal 11 in its stop-the-world, after every
# test had passed) at the exit of some in-process OSMesa renders, reproducibly on one host and not on
# another run of the same binary: leak detection is off for this program only; ASan and UBSan stay on.
set(render_tests_env "")
if(CMAKE_CXX_FLAGS MATCHES "fsanitize=address")
  set(render_tests_env "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()
refshape_add_test(render_tests
  SOURCES run_folder/synthetic_run.cc render/camera_text_test.cc
          render/renderer_test.cc render/run_renderer_test.cc render/sim_run_folder_test.cc
          render/lsan_suppressions.cc
  LIBS refshape::render refshape::cli
  ENV ${render_tests_env})
# Mesh preparation (closedness, simplification) is private to render/: tested through its header.
target_sources(render_tests PRIVATE render/mesh_prepare_test.cc)
target_include_directories(render_tests PRIVATE ${PROJECT_SOURCE_DIR}/render/src)

# `refshape reproduce` on a reduced suite, and the report's statistics.
refshape_add_test(reproduce_tests
  SOURCES experiments/reproduce_test.cc experiments/protocol_test.cc cli/cli_test_util.cc
  LIBS refshape::experiments yaml-cpp)
target_include_directories(reproduce_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
add_dependencies(reproduce_tests refshape)

# The claims of `refshape reproduce`: every rule on synthetic stage folders, claims.json,
# report.md and the README's reproduction summary (its block must be what docs/reproduction/claims.json
# gives; readme_summary rewrites it: scripts/update_readme_summary.sh).
refshape_add_test(claims_tests
  SOURCES experiments/claims_test.cc
  LIBS refshape::experiments yaml-cpp)
add_executable(readme_summary experiments/readme_summary_tool.cc)
target_link_libraries(readme_summary PRIVATE refshape::experiments refshape::warnings)
set_target_properties(readme_summary PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)

# The figure data of `refshape reproduce` (experiments/reproduce/figure_data.h) on synthetic folders.
refshape_add_test(figure_data_tests
  SOURCES experiments/figure_data_test.cc
  LIBS refshape::experiments)

# `refshape plot` and `refshape compare`: their pieces, and the commands on real runs and a sweep.
refshape_add_test(analysis_tests
  SOURCES experiments/analysis_test.cc cli/analysis_cli_test.cc cli/cli_test_util.cc
  LIBS refshape::experiments yaml-cpp)
target_include_directories(analysis_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
add_dependencies(analysis_tests refshape)
# The figures of `refshape reproduce` through the one plotting module (scripts/refshape_plot.py).
add_test(NAME reproduce_figures_draw
  COMMAND ${REFSHAPE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/experiments/plot_reproduce_check.py)

# Sweep and trace figures of `refshape plot`: their properties on the matplotlib objects.
add_test(NAME plot_figures_check
  COMMAND ${REFSHAPE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/experiments/plot_figures_check.py)
# MuJoCo's renderer on EGL where a GPU is present (bench_render_peer prints its frame rate and the
# ratio); without a GPU the test is skipped and says so (bench/README.md).
if(TARGET bench_render_peer)
  add_test(NAME render_peer_egl_gpu COMMAND bench_render_peer --egl-check)
  set_tests_properties(render_peer_egl_gpu PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
# The peer benchmark's pressing case once on both plants: it fails unless the untimed MuJoCo replay
# of the recorded torques reproduces the run's q bit for bit (bench/README.md "Peer: MuJoCo").
if(TARGET bench_peer_mujoco)
  add_test(NAME bench_peer_mujoco_replay COMMAND bench_peer_mujoco --reps 1 --case pressing)
  set_tests_properties(bench_peer_mujoco_replay PROPERTIES TIMEOUT 120)
endif()

# The shipped robot files: tree, inertias, meshes closed and outward, profiles against their URDFs.
add_test(NAME robots_check
  COMMAND ${REFSHAPE_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/check_robots.py)

# The layering: every folder's sources and links against its README's "May include:" rule
# (tests/layering/layering_check.py), and the checker itself on planted violations.
add_test(NAME layering_check
  COMMAND ${REFSHAPE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/layering/layering_check.py ${PROJECT_SOURCE_DIR})
add_test(NAME layering_check_catches_violations
  COMMAND ${REFSHAPE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/layering/layering_check_test.py)
# Every user file through io: no raw file open outside io/ but the allow-list's, each with its reason
# (tests/layering/file_open_check.py), and the check itself on planted opens.
add_test(NAME file_open_check
  COMMAND ${REFSHAPE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/layering/file_open_check.py ${PROJECT_SOURCE_DIR})
add_test(NAME file_open_check_catches_violations
  COMMAND ${REFSHAPE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/layering/file_open_check.py --self-test)

# The fuzz targets of every parser of user input, and the replay of their corpus (tests/fuzz/).
add_subdirectory(fuzz)

# Every YAML file shipped in scenarios/ validated and run for 0.2 s (a smoke test).
refshape_add_test(scenarios_smoke_tests
  SOURCES cli/scenarios_smoke_test.cc cli/cli_test_util.cc
  LIBS refshape::experiments yaml-cpp)
target_include_directories(scenarios_smoke_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
add_dependencies(scenarios_smoke_tests refshape)

# `refshape view` (viewer/): the page's pieces and the command's errors, then the page in a real
# browser (Debian's chromium, headless, software WebGL; skipped with a message without chromium).
refshape_add_test(viewer_tests
  SOURCES viewer/view_page_test.cc cli/view_cli_test.cc cli/cli_test_util.cc
  LIBS refshape::viewer)
target_include_directories(viewer_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
add_dependencies(viewer_tests refshape)
add_test(NAME viewer_browser
  COMMAND ${REFSHAPE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/viewer/view_browser_test.py
          $<TARGET_FILE:refshape> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/viewer_browser)
set_tests_properties(viewer_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# The Python module (python/): its pytest suite, and a tree installed to a temporary prefix, moved,
# then run from there (the CLI and the Python example).
if(REFSHAPE_BUILD_PYTHON)
  add_test(NAME python_tests
    COMMAND ${REFSHAPE_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/python/tests)
  set_tests_properties(python_tests PROPERTIES ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1" TIMEOUT 300)
  add_test(NAME python_install_test
    COMMAND bash ${PROJECT_SOURCE_DIR}/python/tests/install_test.sh ${PROJECT_BINARY_DIR} ${CMAKE_COMMAND}
            ${REFSHAPE_PYTHON_EXECUTABLE})
  set_tests_properties(python_install_test PROPERTIES TIMEOUT 300)
endif()
