# refshape::experiments — what is built from many runs: the sweep engine (`refshape sweep`: expansion,
# child runs, resume, summary; sweep/sweep_engine.h) and the paper reproduction (`refshape reproduce`:
# the suite's sweeps, the figure data, the report, the video; reproduce/reproduce.h) and the analysis
# of one's own runs and sweeps (`refshape plot`, `refshape compare`; analysis/).
add_library(refshape_experiments
  src/sweep/sweep_spec.cc
  src/sweep/run_summary.cc
  src/sweep/summary_stats.cc
  src/sweep/child_process.cc
  src/sweep/folder_lock.cc
  src/sweep/sweep_plan.cc
  src/sweep/sweep_resume.cc
  src/sweep/sweep_launch.cc
  src/sweep/sweep_summary.cc
  src/sweep/sweep_engine.cc
  src/sweep/slurm_engine.cc
  src/reproduce/claims.cc
  src/reproduce/protocol.cc
  src/reproduce/report.cc
  src/reproduce/figure_data.cc
  src/reproduce/reproduce.cc
  src/analysis/run_set.cc
  src/analysis/compare.cc
  src/analysis/plot_python.cc
  src/analysis/plot.cc)
add_library(refshape::experiments ALIAS refshape_experiments)
target_include_directories(refshape_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(refshape_experiments
  PUBLIC refshape::sim refshape::sim_run refshape::run_folder refshape::io
  PRIVATE refshape::render yaml-cpp refshape::warnings)
