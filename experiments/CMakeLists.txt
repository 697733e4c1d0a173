# refshape::experiments — what is built from many runs: the sweep engine (`refshape sweep`: expansion,
# child runs, resume, summary; sweep/sweep_command.h) and the paper reproduction (`refshape reproduce`:
# the suite's sweeps, the figure data, the report, the video; reproduce/reproduce.h) and the analysis
# of one's own runs and sweeps (`refshape plot`, `refshape compare`; analysis/).
add_library(refshape_experiments
  sweep/sweep_spec.cc
  sweep/run_summary.cc
  sweep/summary_stats.cc
  sweep/child_process.cc
  sweep/folder_lock.cc
  sweep/sweep_command.cc
  sweep/slurm_engine.cc
  reproduce/claims.cc
  reproduce/protocol.cc
  reproduce/report.cc
  reproduce/figure_data.cc
  reproduce/reproduce.cc
  analysis/run_set.cc
  analysis/compare.cc
  analysis/plot_python.cc
  analysis/plot.cc)
add_library(refshape::experiments ALIAS refshape_experiments)
target_include_directories(refshape_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})  # "sweep/sweep_command.h"
target_link_libraries(refshape_experiments
  PUBLIC refshape::sim refshape::run_folder refshape::io
  PRIVATE refshape::render yaml-cpp refshape::warnings)
